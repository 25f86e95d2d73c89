"""Build the master's test FMUs (tests/fmu_sources/; not tests/fmus: that would shadow the
``fmus`` package once pytest puts tests/ on sys.path) once per session into a temporary folder.

Each pythonfmu script has a unique module name (qtt_*: all pythonfmu FMUs of a process share
one interpreter). ``CGain`` (tests/fmu_sources/c) and ``CEnum`` (tests/fmu_sources/c_enum,
with Enumeration and String variables) are tiny FMI 2.0 co-simulation FMUs written in C,
compiled here with the system compiler: FMUs not made with pythonfmu. ``CHangTerminate`` and
``CHangStep`` are CGain compiled with ``QTT_HANG`` 1 and 2: a native hang (``sleep`` for ever)
in ``fmi2Terminate`` and in ``fmi2DoStep`` from t = 0.005 s, which Python cannot interrupt.
``C3Types`` (tests/fmu_sources/c3) is an FMI 3.0 co-simulation FMU in C with variables of
most FMI 3.0 types (Float32, Int8, UInt16, Int64, UInt64, String, a Binary the master refuses);
``C3HangTerminate`` and ``C3HangStep`` are it compiled with ``QTT_HANG`` 1 and 2 (the native
hangs of the CHang* FMUs, in ``fmi3Terminate`` and ``fmi3DoStep``). ``QttHangs3`` is the FMI
3.0 twin of ``QttHangs``, built with pythonfmu3.
"""

from __future__ import annotations

import functools
import os
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

HERE = Path(__file__).resolve().parent.parent / "fmu_sources"
SCRIPTS = {
    "QttIntegrator": "qtt_integrator.py",
    "QttGain": "qtt_gain.py",
    "QttFaulty": "qtt_faulty.py",
    "QttFaults": "qtt_faults.py",
    "QttHangs": "qtt_hangs.py",
}
#: The FMI 3.0 scripts (pythonfmu3).
SCRIPTS3 = {"QttHangs3": "qtt_hangs3.py"}


def _build_python(script: Path, dest: Path, fmi: int = 2) -> Path:
    if fmi == 3:
        from pythonfmu3 import FmuBuilder
    else:
        from pythonfmu import FmuBuilder

    before = list(sys.path)
    try:
        return Path(FmuBuilder.build_FMU(script, dest=dest))
    finally:
        sys.path[:] = before
        sys.modules.pop(script.stem, None)


def _build_c(
    dest: Path, name: str, folder: str, identifier: str, defines=(), extra=(), platform="linux64"
) -> Path:
    """Compile ``tests/fmu_sources/<folder>/<identifier>.c`` and the ``extra`` sources there
    (with the ``-D`` ``defines``) into ``<dest>/<name>.fmu``, the library in
    ``binaries/<platform>`` (FMI 3.0: ``x86_64-linux``)."""
    import fmpy

    headers = Path(fmpy.__file__).parent / "c-code"
    work = dest / name
    binaries = work / "binaries" / platform
    binaries.mkdir(parents=True)
    compiler = shutil.which("cc") or shutil.which("gcc")
    subprocess.run(
        [
            compiler,
            "-shared",
            "-fPIC",
            "-O2",
            f"-I{headers}",
            *(f"-D{define}" for define in defines),
            str(HERE / folder / f"{identifier}.c"),
            *(str(HERE / folder / source) for source in extra),
            "-o",
            str(binaries / f"{identifier}.so"),
        ],
        check=True,
        capture_output=True,
    )
    shutil.copy(HERE / folder / "modelDescription.xml", work / "modelDescription.xml")
    fmu = dest / f"{name}.fmu"
    with zipfile.ZipFile(fmu, "w") as archive:
        for path in sorted(work.rglob("*")):
            if path.is_file():
                archive.write(path, path.relative_to(work).as_posix())
    return fmu


@functools.cache
def build_test_fmus() -> dict[str, Path]:
    dest = Path(tempfile.mkdtemp(prefix="quadtrack_test_fmus_"))
    out = {name: _build_python(HERE / script, dest) for name, script in SCRIPTS.items()}
    for name, script in SCRIPTS3.items():
        out[name] = _build_python(HERE / script, dest, fmi=3)
    if os.name == "posix" and (shutil.which("cc") or shutil.which("gcc")):
        out["CGain"] = _build_c(dest, "CGain", "c", "cgain")
        out["CEnum"] = _build_c(dest, "CEnum", "c_enum", "cenum")
        out["C3Types"] = _build_c(
            dest, "C3Types", "c3", "c3types", extra=["stubs3.c"], platform="x86_64-linux"
        )
        for name, where in (("CHangTerminate", 1), ("CHangStep", 2)):
            out[name] = _build_c(dest, name, "c", "cgain", [f"QTT_HANG={where}"])
        for name, where in (("C3HangTerminate", 1), ("C3HangStep", 2)):
            out[name] = _build_c(dest, name, "c3", "c3types", [f"QTT_HANG={where}"],
                                 extra=["stubs3.c"], platform="x86_64-linux")  # fmt: skip
    return out


def write_chain_config(path: Path, fmus: dict[str, Path], stop: float = 0.05) -> Path:
    """A two-component config of the test FMUs at ``path`` (an integrator of u = 1 feeding a
    gain of 2, no mission): what the tests of the generic commands run."""
    path.write_text(
        f"experiment: {{stop: {stop}}}\n"
        f"components:\n  src: {{fmu: {fmus['QttIntegrator']}, start: {{u: 1.0}}}}\n"
        f"  gain: {{fmu: {fmus['QttGain']}, parameters: {{k: 2.0}}}}\n"
        "connections: [src.y -> gain.u]\n"
    )
    return path
