"""Count clean process exits of hosts that ran our FMUs with the Kalman option.

    python benchmarks/bench_exit.py [--runs 20] [--stop 2] [--host fmpy --host cli ...]

Every run is a fresh process that loads the FMU libraries, simulates and then ends
*normally* (no ``os._exit``): the exit status must be 0 and stderr must not show glibc's heap
checks ("corrupted", "double free", "malloc():"). Hosts:

* ``fmpy``: a user's script, ``fmpy.simulate_fmu`` on the VisionEstimator FMU alone with
  ``flow_method = 1`` and a moving target (the Kalman filter updates every frame);
* ``cli``: the project's ``quadtrack.cli.main([...])`` running ``configs/paper.yaml``
  (six FMUs, ``flow_method: 1``) in-process, so ``main`` returns and the interpreter exits
  normally;
* ``libcosim``: libcosimpy running the mission exported as SSP;
* ``ecos``: ecos's C++ command-line host (the ``ecos`` binary of the ``ecospy`` wheel, or
  ``$ECOS``) on the same SSP, with libpython preloaded (a non-Python host: pythonfmu
  initializes and finalizes the interpreter itself).

It prints one line per host, ``host: clean/runs``, with the statuses of the others, and
exits with status 1 if any run of any host was not clean. The FMUs and the SSP are built
from this checkout (``QUADTRACK_BUILD_DIR`` is honoured).
"""

from __future__ import annotations

import argparse
import collections
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
HEAP_ERRORS = ("corrupted", "double free", "malloc():", "free():", "Segmentation fault")

FMPY_SCRIPT = """
import math, sys
import numpy as np
from fmpy import simulate_fmu
step, stop = 1.0 / 120.0, float(sys.argv[2])
t = np.arange(0.0, stop + step, step)
k = np.floor(t * 30.0)  # camera frames at 30 Hz
cu, cn = 320.0 + 40.0 * np.sin(0.8 * k / 30.0), 240.0 + 30.0 * np.cos(0.6 * k / 30.0)
half = 25.0
rows = [t, cu - half, cu + half, cu + half, cu - half, cn - half, cn - half, cn + half,
        cn + half, np.ones_like(t, bool), k.astype(np.int32)]
names = ["u1", "u2", "u3", "u4", "n1", "n2", "n3", "n4", "visible", "frame"]
dtype = [("time", float)] + [(n, float) for n in names[:8]] + [("visible", bool),
         ("frame", np.int32)]
signal = np.array(list(zip(*rows)), dtype=dtype)
result = simulate_fmu(sys.argv[1], stop_time=stop, step_size=step, output_interval=step,
                      start_values={"flow_method": 1, "alt": 5.0}, input=signal,
                      output=["dex", "valid"], validate=False)
assert result["valid"][-1], "the target was never tracked"
print("dex", result["dex"][-1])
"""

CLI_SCRIPT = """
import os, sys
from quadtrack.cli import main
sys.exit(main(["run", sys.argv[1], "--stop", sys.argv[2], "--quiet", "--out", sys.argv[3]]))
"""

LIBCOSIM_SCRIPT = """
import sys
from orchestrator.interop import libcosim_ssp
result = libcosim_ssp(sys.argv[1], float(sys.argv[2]), ["vision.dex"], 10)
print("rows", len(result["time"]))
"""


def ecos_binary() -> str | None:
    """The ecos command-line host: ``$ECOS``, on ``PATH``, or inside the ecospy package."""
    if os.environ.get("ECOS"):
        return os.environ["ECOS"]
    found = shutil.which("ecos")
    if found:
        return found
    try:
        import ecospy
    except ImportError:
        return None
    candidate = Path(ecospy.__file__).parent / "binaries" / "ecos"
    return str(candidate) if candidate.exists() else None


def libpython() -> str:
    return str(Path(sysconfig.get_config_var("LIBDIR")) / sysconfig.get_config_var("INSTSONAME"))


def host_commands(work: Path, stop: float) -> dict[str, tuple[list[str], dict]]:
    """``host -> (argv, extra environment)`` for every host available here."""
    from fmus.fmi.build import fmu_path

    env = {"PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    scripts = {}
    for name, text in (("fmpy", FMPY_SCRIPT), ("cli", CLI_SCRIPT), ("libcosim", LIBCOSIM_SCRIPT)):
        scripts[name] = work / f"{name}_host.py"
        scripts[name].write_text(text)
    ssp = work / "paper.ssp"
    subprocess.run(
        [sys.executable, "-m", "quadtrack.cli", "export-ssp", str(ROOT / "configs/paper.yaml"),
         "-o", str(ssp), "--stop", str(stop)],
        check=True, env=os.environ | env, stdout=subprocess.DEVNULL, cwd=ROOT,
    )  # fmt: skip
    vision = str(fmu_path("VisionEstimator"))
    config = str(ROOT / "configs/paper.yaml")
    commands = {
        "fmpy": ([sys.executable, str(scripts["fmpy"]), vision, str(max(stop, 1.0))], env),
        "cli": ([sys.executable, str(scripts["cli"]), config, str(stop), str(work / "run")], env),
        "libcosim": ([sys.executable, str(scripts["libcosim"]), str(ssp), str(stop)], env),
    }
    ecos = ecos_binary()
    if ecos:
        site = sysconfig.get_paths()["purelib"]
        ecos_args = ["simulate", "--path", str(ssp), "--stopTime", str(stop), "--stepSize", "0.001"]
        commands["ecos"] = (
            [ecos, *ecos_args, "--noCsv", "-l", "err"],
            {"LD_PRELOAD": libpython(), "PYTHONHOME": sys.base_prefix, "PYTHONPATH": site},
        )
    return commands


def clean(returncode: int, stderr: str) -> bool:
    return returncode == 0 and not any(text in stderr for text in HEAP_ERRORS)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--stop", type=float, default=2.0, help="simulated seconds per run")
    parser.add_argument("--host", action="append", choices=["fmpy", "cli", "libcosim", "ecos"])
    args = parser.parse_args(argv)
    failed = False
    with tempfile.TemporaryDirectory(prefix="quadtrack_exit_") as tmp:
        work = Path(tmp)
        commands = host_commands(work, args.stop)
        for host in args.host or list(commands):
            if host not in commands:
                print(f"{host}: not available here")
                continue
            command, env = commands[host]
            statuses = collections.Counter()
            sample = ""
            for _ in range(args.runs):
                done = subprocess.run(
                    command, env=os.environ | env, capture_output=True, text=True, cwd=work
                )
                ok = clean(done.returncode, done.stderr)
                statuses["clean" if ok else f"rc={done.returncode}"] += 1
                if not ok and not sample:
                    sample = done.stderr.strip().splitlines()[-3:]
            print(f"{host}: {statuses['clean']}/{args.runs} clean {dict(statuses)}", flush=True)
            if sample:
                print(f"  {host} stderr (last lines): {sample}", flush=True)
            failed |= statuses["clean"] != args.runs
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
