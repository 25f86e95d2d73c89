"""The compiled tick loop (orchestrator/engine/_tickloop.c, orchestrator.engine.native)
against the Python loop it replaces: the same result.csv bytes, the same errors, the same
end of a run; which one ran is in run.json. The tests that need the extension are skipped
where it was not built (no C compiler at install); with ``COSIM_LOOP=python`` every other
test of the suite runs the Python loop."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from orchestrator.engine import native
from orchestrator.errors import OutputError, SimulationError, SlaveError
from quadtrack import load, simulate

ROOT = Path(__file__).resolve().parent.parent
needs_loop = pytest.mark.skipif(native._tickloop is None, reason=native.MISSING or "built")


def _chain(test_fmus, algorithm: str) -> dict:
    """An integrator feeding two gains through scaled connections, Integer and Boolean
    connections (set only on a change), recorded every 2 ticks."""
    return {
        "experiment": {"stop": 0.2, "step": 0.001, "algorithm": algorithm, "seed": 3},
        "components": {
            "a": {"fmu": str(test_fmus["QttIntegrator"]), "start": {"u": 1.5, "n_in": 3,
                  "flag_in": True}},  # fmt: skip
            "b": {"fmu": str(test_fmus["QttIntegrator"]), "multiple": 3},
            "g": {"fmu": str(test_fmus["QttGain"]), "parameters": {"k": -0.7, "b": 0.1}},
            "c": {"fmu": str(test_fmus["CGain"])},
        },
        "connections": [
            "a.n_out -> b.n_in",
            "a.flag_out -> b.flag_in",
            {"from": "a.y", "to": "g.u", "factor": 10.0, "offset": 1.0 / 3.0},
            {"from": "g.y", "to": "b.u", "factor": 0.1, "offset": -0.3},
            {"from": "b.y", "to": "c.u", "factor": math.pi, "offset": 0.0},
        ],
        "record": {"interval": 0.002, "variables": ["a.*", "b.*", "g.y", "c.*"]},
    }


def _both(system_of, tmp_path, **options) -> tuple[bytes, dict, bytes, dict]:
    """result.csv and info of the Python loop and of the compiled one (a fresh system each)."""
    out = {}
    for loop in ("python", "compiled"):
        _result, info = simulate(system_of(), out=tmp_path / loop, loop=loop, **options)
        out[loop] = ((tmp_path / loop / "result.csv").read_bytes(), info)
    return (*out["python"], *out["compiled"])


@needs_loop
@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_a_system_with_scaled_connections_gives_the_same_bytes_in_both_loops(
    test_fmus, tmp_path, algorithm
):
    python, p_info, compiled, c_info = _both(lambda: load(_chain(test_fmus, algorithm)),
                                             tmp_path)  # fmt: skip
    assert p_info["loop"] == "python (asked for)" and c_info["loop"] == "compiled (C)"
    assert python == compiled and len(python.splitlines()) == 102


@needs_loop
@pytest.mark.parametrize("config, stop", [("configs/paper.yaml", 1.5),
                                          ("configs/paper_multirate.yaml", 1.5),
                                          ("configs/paper_rendered.yaml", 0.5)])  # fmt: skip
def test_the_mission_gives_the_same_bytes_in_both_loops_and_in_process(config, stop, tmp_path):
    """Through the FMUs with each loop, and in process with the compiled loop (the model
    slaves' batches through their attribute dictionaries)."""
    python, _, compiled, info = _both(lambda: load(config, stop=stop), tmp_path)
    assert info["loop"] == "compiled (C)" and python == compiled
    _result, info = simulate(load(config, stop=stop), out=tmp_path / "in", in_process=True)
    assert info["loop"] == "compiled (C)"
    assert (tmp_path / "in" / "result.csv").read_bytes() == compiled


@needs_loop
def test_an_fmi3_system_and_an_event_override_give_the_same_bytes(test_fmus, tmp_path):
    """The FMI 3.0 builds of the project's models, with an event that detaches a connected
    input for a window and attaches it again (the compiled loop takes the pulls anew)."""
    events = [{"at": 0.3, "until": 0.6, "set": {"controller.ez": 0.5}}]

    def system():
        return load({"extends": str(ROOT / "configs/paper.yaml"), "events": events}, fmi=3,
                    stop=0.8)  # fmt: skip

    python, _, compiled, info = _both(system, tmp_path)
    assert info["loop"] == "compiled (C)" and python == compiled


def _faulty(test_fmus, mode: int) -> dict:
    return {
        "experiment": {"stop": 0.02},
        "components": {
            "src": {"fmu": str(test_fmus["QttIntegrator"])},
            "bad": {"fmu": str(test_fmus["QttFaults"]), "parameters": {"mode": mode,
                    "fail_at": 0.004}},  # fmt: skip
        },
        "connections": [],
        "record": {"variables": ["src.y", "bad.y"]},
    }


@needs_loop
@pytest.mark.parametrize("mode, error", [(1, SlaveError), (2, SlaveError), (3, OutputError)])
def test_a_failure_is_the_same_error_at_the_same_tick_in_both_loops(test_fmus, tmp_path,
                                                                     mode, error):  # fmt: skip
    seen = {}
    for loop in ("python", "compiled"):
        with pytest.raises(error) as raised:
            simulate(load(_faulty(test_fmus, mode)), out=tmp_path / loop, loop=loop)
        info = raised.value.info
        seen[loop] = (str(raised.value), info["ticks_done"], info["phase"],
                      (tmp_path / loop / "result.csv").read_bytes())  # fmt: skip
    assert seen["python"] == seen["compiled"]


def _float32_overflow(c3: str, connected: bool) -> dict:
    """y32 = (float) x + u32 is inf once x = 1e40 (a finite double): after the first step
    (x' = gain u, 1e43 * 1e-3). Connected, y32 is a hot get (checked after each step), else a
    cold one (checked on recorded ticks, every 2 ms here)."""
    components = {"c": {"fmu": c3, "parameters": {"label": "z", "gain": 1.0},
                        "start": {"u": 1.0e43}}}  # fmt: skip
    if connected:
        components["d"] = {"fmu": c3, "parameters": {"label": "z"}}
    return {
        "experiment": {"stop": 0.01},
        "components": components,
        "connections": ["c.y32 -> d.u32"] if connected else [],
        "record": {"interval": 0.002, "variables": ["c.steps"]},
    }


@needs_loop
@pytest.mark.parametrize("connected, when", [(True, "0.001"), (False, "0.002")])
def test_a_float32_output_that_overflows_is_the_same_error_in_both_loops(
    test_fmus, tmp_path, connected, when
):
    if "C3Types" not in test_fmus:
        pytest.skip("no C compiler")
    seen = {}
    for loop in ("python", "compiled"):
        system = load(_float32_overflow(str(test_fmus["C3Types"]), connected))
        expected = rf"output y32 is inf \(at t = {when} s\)"
        with pytest.raises(OutputError, match=expected) as raised:
            simulate(system, out=tmp_path / loop, loop=loop)
        seen[loop] = (str(raised.value), raised.value.info["ticks_done"],
                      (tmp_path / loop / "result.csv").read_bytes())  # fmt: skip
    assert seen["python"] == seen["compiled"]


def test_the_python_loop_is_forced_by_the_environment(test_fmus, monkeypatch):
    monkeypatch.setenv(native.ENVIRONMENT, "python")
    _result, info = simulate(load(_chain(test_fmus, "jacobi")))
    assert info["loop"] == f"python ({native.ENVIRONMENT}=python)"
    with pytest.raises(ValueError, match="expected 'python' or 'compiled'"):
        simulate(load(_chain(test_fmus, "jacobi")), loop="fast")


def test_what_the_compiled_loop_cannot_move_runs_the_python_loop(test_fmus):
    """String variables connected (the C loop moves numbers only): the Python loop, said."""
    data = {
        "experiment": {"stop": 0.005},
        "components": {"e": {"fmu": str(test_fmus["CEnum"])},
                       "f": {"fmu": str(test_fmus["CEnum"])}},  # fmt: skip
        "connections": ["e.label_out -> f.text_in"],
        "record": {"variables": ["f.mode_out"]},
    }
    if native._tickloop is None:
        pytest.skip(native.MISSING)
    _result, info = simulate(load(data))
    assert info["loop"].startswith("python (values of C type c_char_p")
    with pytest.raises(SimulationError, match="the compiled loop cannot run this system"):
        simulate(load(data), loop="compiled")


_STALE = """
import sys, types
sys.modules["orchestrator.engine._tickloop"] = types.ModuleType("_tickloop")  # no LAYOUT
from orchestrator.engine import native
print(native._tickloop is None, native.MISSING)
"""


def test_a_build_of_an_older_source_is_not_used():
    """An extension built before its source changed (a work tree not rebuilt) would take
    specs of another layout: the Python loop runs instead, and says why."""
    done = subprocess.run([sys.executable, "-c", _STALE], cwd=ROOT, capture_output=True,
                          text=True, timeout=120)  # fmt: skip
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.startswith("True the compiled loop was built from an older source")


_RUN_JSON = """
import json, sys
from quadtrack.cli import main
code = main(["run", sys.argv[1], "--stop", "0.05", "--out", sys.argv[2], "--quiet"])
sys.exit(code)
"""


def test_run_json_says_the_loop_and_the_kernels_compiled_where_they_can_be(tmp_path):
    """The README's run: the compiled loop and compiled kernels wherever the extension and a
    C compiler are there (else the Python loop and kernels, as said)."""
    from fmus.fmi.build import compiler_stamp

    env = {k: v for k, v in os.environ.items() if k not in (native.ENVIRONMENT,
                                                            "QUADTRACK_KERNELS")}  # fmt: skip
    done = subprocess.run([sys.executable, "-c", _RUN_JSON, "configs/paper.yaml",
                           str(tmp_path / "out")], cwd=ROOT, env=env, capture_output=True,
                          text=True, timeout=600)  # fmt: skip
    assert done.returncode == 0, done.stderr[-2000:]
    record = json.loads((tmp_path / "out" / "run.json").read_text())
    log = record["initialization_log"]
    if native._tickloop is not None:
        assert record["loop"] == "compiled (C)"
    else:
        assert record["loop"].startswith("python (the compiled loop is not built")
    if compiler_stamp() is not None:
        assert log["uav"] == ["Quadrotor: kernels: plant compiled (mypyc)",
                              "Quadrotor: FMI access compiled (mypyc)"]  # fmt: skip
    else:
        assert log["uav"] == ["Quadrotor: kernels: plant Python", "Quadrotor: FMI access Python"]
