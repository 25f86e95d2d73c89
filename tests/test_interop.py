"""The FMUs and the exported SSP in other FMI tools: libcosim (libcosimpy) and fmpy.

Every other tool runs in its own subprocess (``python -m orchestrator.interop ...``): a
pythonfmu library must not be loaded from two folders in one process, and each tool extracts
the FMU to its own folder (orchestrator/slave.py). The references (``quadtrack run`` in Jacobi
mode, ``simulate_single``) run in this process.
"""

import json
import math
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from quadtrack import run, simulate_single
from quadtrack.project import export_ssp

ROOT = Path(__file__).resolve().parents[1]
#: The paper's system at one rate: libcosim hands values between components of different
#: rates otherwise than the master (docs/interop.md, "Multi-rate"), and paper.yaml's
#: altimeter runs at 100 Hz (multiple: 10); paper_ideal.yaml has the same FMUs at 1 kHz.
PAPER = ROOT / "configs" / "paper_ideal.yaml"

try:
    import libcosimpy  # noqa: F401

    HAVE_LIBCOSIM = True
except ImportError:  # pragma: no cover - CI installs it (pyproject: test -> interop)
    HAVE_LIBCOSIM = False
needs_libcosim = pytest.mark.skipif(
    not HAVE_LIBCOSIM, reason="libcosimpy cannot be imported (pip install quadtrack[interop])"
)


def tool(*args, timeout=300):
    """Run ``python -m orchestrator.interop ARGS`` in a fresh process; raise on failure."""
    done = subprocess.run(
        [sys.executable, "-m", "orchestrator.interop", *map(str, args)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    if done.returncode != 0:
        tail = "\n".join((done.stderr or done.stdout).splitlines()[-15:])
        raise AssertionError(f"orchestrator.interop {args[0]} failed ({done.returncode}):\n{tail}")


# -- the paper system: libcosim vs quadtrack run (Jacobi) -----------------------------------


def _libcosim_time_jacobi(monkeypatch):
    """Our Jacobi step handing the FMUs libcosim's t and h (integer ns, then doubles)."""
    import orchestrator.engine.algorithm as A
    import orchestrator.engine.native as native

    def step(self, k):
        ns = int(round(self.step_size * 1e9))
        t = (k * ns) / 1e9  # libcosim's to_double_time_point
        nodes = self.active(k)
        for node in nodes:
            node.pull()
            for batch in node.sets:
                assert batch.call() <= 1
            h = ((k + node.multiple) * ns) / 1e9 - t  # libcosim's to_double_duration(d, t)
            assert node.do_step(t, h) <= 1
        for node in nodes:
            self._get(node, k)

    monkeypatch.setattr(A.Jacobi, "step", step)
    # the compiled tick loop (built wherever a C compiler is) steps Jacobi itself: keep the
    # patched Python step in charge
    monkeypatch.setenv(native.ENVIRONMENT, native.PYTHON)


@needs_libcosim
@pytest.mark.parametrize("libcosim_time", [False, True], ids=["our-time", "libcosim-time"])
def test_paper_system_in_libcosim_matches_jacobi_within_1e_6(tmp_path, monkeypatch, libcosim_time):
    """With our own t and h the UAV position agrees within ~2e-14 m; handing the FMUs
    libcosim's t and h instead, it is identical to the last bit (the cause of the residue)."""
    if libcosim_time:
        _libcosim_time_jacobi(monkeypatch)
    stop = 3.0
    ssp = export_ssp(PAPER, tmp_path / "paper.ssp", stop=stop, algorithm="jacobi")
    names = ["uav.x", "uav.y", "uav.z"]
    out = tmp_path / "libcosim.json"
    every = 10  # paper.yaml records every 10 ms
    with ThreadPoolExecutor(1) as pool:  # libcosim runs while we run
        job = pool.submit(
            tool, "libcosim-ssp", ssp, "--stop", stop, "--every", every,
            *[a for n in names for a in ("--var", n)], "--out", out,
        )  # fmt: skip
        ours = run(ssp, out=tmp_path / "ours")  # the SSP itself, Jacobi from its annotation
        job.result()
    theirs = json.loads(out.read_text())
    assert len(theirs["time"]) == len(ours) - 1  # libcosim: no row at the start time
    assert np.allclose(theirs["time"], ours["time"][1:], rtol=0, atol=1e-12)
    worst = 0.0
    for name in names:
        diff = np.abs(np.asarray(theirs[name]) - ours[name][1:])
        worst = max(worst, float(diff.max()))
    # same trajectories; the residue (~2e-14 m) is the communication step the FMUs are given:
    # libcosim passes h = t(k+1) - t(k) computed in doubles from integer nanoseconds (not
    # exactly 0.001 s at 399 of the first 3000 steps), we pass h = 0.001 (docs/interop.md)
    assert worst < 1e-6, worst
    if libcosim_time:
        assert worst == 0.0, worst
    assert ours["uav.z"][-1] > 0.5  # it flew: the comparison is not between two rests


try:
    import ecospy  # noqa: F401  (loads ecos's C++ library, which needs Debian's libtbb12)

    HAVE_ECOS = True
except (ImportError, OSError):  # pragma: no cover - .ci/run installs both
    HAVE_ECOS = False


@pytest.mark.skipif(
    not HAVE_ECOS,
    reason="ecospy cannot be loaded (pip install quadtrack[interop]; apt-get install libtbb12)",
)
def test_paper_system_in_ecos_applies_every_parameter_and_matches_jacobi(tmp_path):
    """ecos applies parameter sets by name: the export names them all alike, so ecos (given
    that name) runs the system with every parameter, as quadtrack does. ecos adds its step
    to a floating-point time, so the FMUs see times a few ulp off ours: agreement, not
    identity."""
    stop = 3.0
    ssp = export_ssp(PAPER, tmp_path / "paper.ssp", stop=stop, algorithm="jacobi")
    names = ["uav.x", "uav.y", "uav.z", "uav.m"]
    out = tmp_path / "ecos.json"
    tool("ecos-ssp", ssp, "--stop", stop, "--every", 10,
         *[a for n in names for a in ("--var", n)], "--out", out)  # fmt: skip
    theirs = json.loads(out.read_text())
    ours = run(ssp)
    assert theirs["uav.m"][-1] == 0.7475  # the plant's mass from paper.yaml, not the default
    assert np.allclose(theirs["time"], ours["time"][1:], rtol=0, atol=1e-9)
    for name in ("uav.x", "uav.y", "uav.z"):
        assert np.max(np.abs(np.asarray(theirs[name]) - ours[name][1:])) < 1e-6, name
    assert ours["uav.z"][-1] > 0.5


@needs_libcosim
@pytest.mark.skipif(not HAVE_ECOS, reason="ecospy cannot be loaded (apt-get install libtbb12)")
def test_libcosim_and_ecos_apply_system_parameters_through_the_components_sets(tmp_path):
    """Neither tool applies the system's own parameter bindings (both load them, and both
    refuse a connection from a system connector): they get a system parameter's value from
    the copy the export writes into each bound component's parameter set."""
    sets = ["parameters.target_half_side=0.25", "parameters.camera_mount_z=-0.08"]
    ssp = export_ssp(PAPER, tmp_path / "bound.ssp", sets, stop=0.01, algorithm="jacobi")
    names = ["target.half_size", "camera.half_size", "vision.half_size", "camera.cam_z",
             "vision.cam_offset"]  # fmt: skip
    expected = [0.25, 0.25, 0.25, -0.08, 0.08]
    for name in ("libcosim-ssp", "ecos-ssp"):
        out = tmp_path / f"{name}.json"
        tool(name, ssp, "--stop", 0.01, "--every", 10,
             *[a for n in names for a in ("--var", n)], "--out", out)  # fmt: skip
        theirs = json.loads(out.read_text())
        assert [theirs[n][-1] for n in names] == expected, name


# -- each FMU alone: fmpy.simulate_fmu and libcosim vs simulate_single -----------------------

STOP, STEP = 0.5, 1e-3


def _square(t):
    """Pixel corners of a square target drifting across the image (VisionEstimator input)."""
    cu, cn, half = 320 + 40 * math.sin(2 * t), 240 + 30 * math.cos(3 * t), 22 + 4 * t
    rot = 0.3 * t
    out = {}
    for i, (a, b) in enumerate(((1, 1), (-1, 1), (-1, -1), (1, -1)), start=1):
        du = half * (a * math.cos(rot) - b * math.sin(rot))
        dn = half * (a * math.sin(rot) + b * math.cos(rot))
        out[f"u{i}"], out[f"n{i}"] = cu + du, cn + dn
    return out


def _errors(t):
    return {
        "ex": 1.0 - 0.2 * t, "ey": 0.5 * math.sin(3 * t), "ez": 2.0 - t,
        "dex": -0.2, "dey": 1.5 * math.cos(3 * t), "dez": -1.0, "psi_d": 0.1,
        "phi": 0.02 * math.sin(9 * t), "theta": -0.03 * math.cos(7 * t), "psi": 0.05 * t,
        "p": 0.18 * math.cos(9 * t), "q": 0.21 * math.sin(7 * t), "r": 0.05,
        "vx": 0.2, "vy": -0.1 * t, "vz": 1.0,
    }  # fmt: skip


CASES = {
    "Quadrotor": (
        {"gps_pos_noise": 0.02, "imu_rate_noise": 0.005, "seed": 4},
        lambda t: {f"w{i}": 240.0 + 10 * math.sin(2 * math.pi * 3 * t + i) for i in range(1, 5)}
        | {"fdx": 0.01 * math.sin(5 * t), "tdz": 1e-4},
    ),
    "GroundTarget": ({"motion": 2, "speed": 1.2, "turn_rate": 0.2}, lambda t: {}),
    "Camera": (
        {"pixel_noise": 0.5, "seed": 5},
        lambda t: {
            "x": 0.3 * math.sin(2 * math.pi * t), "y": 0.2 * math.cos(2 * math.pi * t),
            "z": 5.0 + 0.5 * t, "phi": 0.05 * math.sin(4 * t), "theta": 0.04 * math.cos(3 * t),
            "psi": 0.3 * t, "xt": 0.5, "yt": -0.3, "zt": 0.0, "psit": 0.2 * t,
        },
    ),
    "VisionEstimator": (
        {"flow_method": 1},  # the Kalman-smoothed flow: filterpy in the FMU's Python
        lambda t: _square(t) | {
            "visible": t > 0.05, "frame": int(t * 30), "phi": 0.01 * math.sin(5 * t),
            "theta": 0.01, "psi": 0.2 * t, "psi_dot": 0.2, "alt": 5.0 - t,
        },
    ),
    "MissionGuidance": (
        {},
        lambda t: {
            "x": 0.5 * t, "y": 0.2 * t, "z": 0.1 + 2 * t, "vx": 0.5, "vy": 0.2, "vz": 2.0,
            "visible": t > 0.3, "in_cca": t > 0.2, "r_cca": 2.0, "vis_ex": 0.3, "vis_ey": -0.2,
            "vis_ez": 1.0, "vis_dex": 0.0, "vis_dey": 0.1, "vis_dez": 0.0, "vis_valid": t > 0.35,
        },
    ),
    "SlidingModeController": ({}, _errors),
    "PidController": ({}, _errors),
}  # fmt: skip


def _table(model, fmu_file):
    from fmpy import read_model_description

    start_values, inputs = CASES[model]
    description = read_model_description(str(fmu_file))
    outputs = [v.name for v in description.modelVariables if v.causality == "output"]
    times = [k * STEP for k in range(int(round(STOP / STEP)) + 1)]
    rows = [inputs(t) for t in times]
    return {
        "stop": STOP, "step": STEP, "start_values": start_values, "time": times,
        "inputs": {n: [r[n] for r in rows] for n in rows[0]}, "outputs": outputs,
    }  # fmt: skip


@pytest.fixture(scope="module")
def alone(tmp_path_factory, fmu):
    """For every model: (reference, fmpy result, libcosim result or None), the two tools run
    in parallel subprocesses, one per tool and FMU."""
    folder = tmp_path_factory.mktemp("alone")
    jobs, tables = {}, {}
    with ThreadPoolExecutor(2) as pool:
        for model in CASES:
            path = fmu(model)
            table = tables[model] = _table(model, path)
            spec = folder / f"{model}.json"
            spec.write_text(json.dumps(table))
            for name in ("fmpy-fmu", "libcosim-fmu") if HAVE_LIBCOSIM else ("fmpy-fmu",):
                out = folder / f"{model}.{name}.json"
                jobs[model, name] = (pool.submit(tool, name, path, "--inputs", spec,
                                                 "--out", out), out)  # fmt: skip
        refs = {}
        for model in CASES:
            table = tables[model]
            inputs = table["inputs"]
            refs[model] = simulate_single(
                fmu(model), STOP, STEP, start_values=table["start_values"],
                inputs=lambda t, i=inputs: {n: v[int(round(t / STEP))] for n, v in i.items()},
                outputs=table["outputs"],
            )  # fmt: skip
        results = {}
        for (model, name), (job, out) in jobs.items():
            job.result()
            results[model, name] = json.loads(out.read_text())
    return refs, results, tables


def _compare(ref, theirs, outputs, offset):
    worst = {}
    for name in outputs:
        a = np.asarray(theirs[name], dtype=float)
        b = ref[name][offset:].astype(float)
        assert a.shape == b.shape, (name, a.shape, b.shape)
        worst[name] = float(np.max(np.abs(a - b) / (1.0 + np.abs(b))))
    return worst


@pytest.mark.parametrize("model", list(CASES))
def test_each_fmu_alone_in_fmpy_simulate_fmu_matches_simulate_single(alone, model):
    refs, results, tables = alone
    ref, theirs = refs[model], results[model, "fmpy-fmu"]
    assert np.allclose(theirs["time"], ref["time"], atol=1e-12)
    worst = _compare(ref, theirs, tables[model]["outputs"], 0)
    # fmpy interpolates Real inputs linearly in its table: at the table's own times that is
    # the table value to within an ulp or so, hence a tolerance, not equality
    assert max(worst.values()) < 1e-12, {k: v for k, v in worst.items() if v}
    assert any(np.ptp(ref[n].astype(float)) > 0 for n in tables[model]["outputs"])


@needs_libcosim
@pytest.mark.parametrize("model", list(CASES))
def test_each_fmu_alone_in_libcosim_matches_simulate_single(alone, model):
    refs, results, tables = alone
    ref, theirs = refs[model], results[model, "libcosim-fmu"]
    assert np.allclose(theirs["time"], ref["time"][1:], atol=1e-12)
    worst = _compare(ref, theirs, tables[model]["outputs"], 1)
    # libcosim hands the FMU t = k * 1e6 ns / 1e9 and h = t(k+1) - t(k) (in doubles), not
    # k * 0.001 and 0.001: integrating models may differ in the last bits
    assert max(worst.values()) < 1e-12, {k: v for k, v in worst.items() if v}


def test_libcosim_refuses_an_fmi3_fmu_or_ssp_in_one_line(tmp_path):
    """libcosim has no FMI 3.0 support (an FMI 3.0 local slave crashes its process): the
    runner refuses it before loading anything, one line on stderr, exit status 1; an FMI 2.0
    SSP of the same system is not refused."""
    from fmus.fmi.build import fmu_path
    from orchestrator.interop import refuse_fmi3

    table = tmp_path / "table.json"
    table.write_text(json.dumps({"stop": 0.01, "step": 0.001, "time": [], "inputs": {},
                                 "outputs": ["x"]}))  # fmt: skip
    fmu = fmu_path("GroundTarget", fmi=3)
    ssp = export_ssp(PAPER, tmp_path / "paper3.ssp", fmi=3)
    for args, named in (
        (["libcosim-fmu", fmu, "--inputs", table], "GroundTarget.fmu is FMI 3.0"),
        (["libcosim-ssp", ssp, "--stop", 0.01], "Camera.fmu, GroundTarget.fmu, "),
    ):
        done = subprocess.run(
            [sys.executable, "-m", "orchestrator.interop", *map(str, args), "--out",
             str(tmp_path / "r.json")],
            cwd=ROOT, capture_output=True, text=True, timeout=120,
        )  # fmt: skip
        assert done.returncode == 1, done.stderr
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith(f"error: {args[0]}: "), done.stderr
        assert named in lines[0] and "libcosim runs FMI 1.0 and 2.0 FMUs only" in lines[0]
    assert refuse_fmi3("libcosim-ssp", export_ssp(PAPER, tmp_path / "paper2.ssp")) is None
    assert refuse_fmi3("ecos-ssp", ssp) is None


# -- the recipes of docs/interop.md, run as written ------------------------------------------


def doc_block(marker_text: str, language: str) -> str:
    """The first ``language`` fenced block of docs/interop.md after ``marker_text``."""
    text = (ROOT / "docs" / "interop.md").read_text()
    after = text[text.index(marker_text) :]
    start = after.index(f"```{language}\n") + len(language) + 4
    return after[start : after.index("```", start)]


def python3_first(tmp_path) -> dict:
    """An environment whose ``python3`` is this interpreter (the recipes call python3)."""
    import os

    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    (bin_dir / "python3").symlink_to(sys.executable)
    return {**os.environ, "PATH": f"{bin_dir}:{os.environ['PATH']}", "PYTHONPATH": str(ROOT)}


@pytest.mark.skipif(not HAVE_ECOS, reason="ecospy cannot be loaded (apt-get install libtbb12)")
def test_the_ecos_command_line_of_the_docs_runs_the_exported_system(tmp_path):
    """docs/interop.md's ecos recipe (the loader, LD_PRELOAD, PYTHONHOME), 0.05 s of the
    exported paper system: exit 0, every row, the UAV where quadtrack run (Jacobi) has it."""
    script = doc_block("<!-- the ecos command line", "sh")
    script = script.replace("--stopTime 3", "--stopTime 0.05")
    assert "--stopTime 0.05" in script
    ssp = export_ssp(PAPER, tmp_path / "paper.ssp", stop=0.05, algorithm="jacobi")
    done = subprocess.run(["bash", "-e", "-c", script], cwd=tmp_path, env=python3_first(tmp_path),
                          capture_output=True, text=True, timeout=600)  # fmt: skip
    assert done.returncode == 0, done.stderr[-2000:] + done.stdout[-2000:]
    lines = (tmp_path / "paper.csv").read_text().splitlines()
    header = [cell.strip() for cell in lines[0].split(",")]
    rows = [[float(cell) for cell in line.split(",")] for line in lines[1:]]
    ours = run(ssp)
    assert len(rows) == 50  # ecos logs 0 to 0.049 s, each row the state at its time
    ecos_z = {round(row[header.index("time")], 9): row[header.index("uav::z[REAL]")]
              for row in rows}  # fmt: skip
    compared = [(t, z) for t, z in zip(ours["time"], ours["uav.z"]) if round(t, 9) in ecos_z]
    assert len(compared) == 5  # 0 to 0.04 s, recorded every 0.01 s
    for t, z in compared:  # ecos prints 6 significant digits
        assert abs(ecos_z[round(t, 9)] - z) <= 5e-7, (t, ecos_z[round(t, 9)], z)
    assert abs(ours["uav.z"][4] - ours["uav.z"][0]) > 1e-4  # it moved: not two rests compared


@needs_libcosim
def test_the_libcosim_snippet_of_the_docs_is_quiet_and_reads_by_value_reference(tmp_path):
    """docs/interop.md's libcosim block as written: one line, the UAV's position after 1 s
    as quadtrack run (Jacobi) has it to the printed millimetre."""
    export_ssp(PAPER, tmp_path / "paper.ssp", stop=1.0, algorithm="jacobi")
    done = subprocess.run([sys.executable, "-c", doc_block("## Running in libcosim", "python")],
                          cwd=tmp_path, env=python3_first(tmp_path), capture_output=True,
                          text=True, timeout=600)  # fmt: skip
    assert done.returncode == 0, done.stderr[-2000:]
    ours = run(tmp_path / "paper.ssp")
    x, y, z = (ours[f"uav.{n}"][-1] for n in "xyz")
    assert done.stdout.splitlines() == [f"t = 1 s: uav at ({x:.3f}, {y:.3f}, {z:.3f}) m"]
    assert done.stderr == ""


def test_the_interop_help_keeps_its_examples_line_by_line():
    done = subprocess.run([sys.executable, "-m", "orchestrator.interop", "--help"], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)  # fmt: skip
    assert done.returncode == 0
    import orchestrator.interop

    lines = done.stdout.splitlines()
    written = [line for line in orchestrator.interop.__doc__.splitlines() if "--out" in line]
    assert len(written) == 4
    for line in written:  # each example line as the docstring has it, not run together
        assert line.replace("\\\\", "\\") in lines, line
    for tool in ("libcosim-ssp", "ecos-ssp", "libcosim-fmu", "fmpy-fmu"):
        assert any(line.split()[:1] == [tool] for line in lines), tool
