"""The master through real FMUs: algorithms, multi-rate, initialization, events, failures,
results on disk, the CLI, a C FMU and the project's Quadrotor (orchestrator.engine.execution)."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
import yaml
from fmpy.util import read_csv

from orchestrator.errors import InitializationError, OutputError, SlaveError
from quadtrack import load, run, simulate
from quadtrack.cli import main


def chain(test_fmus, algorithm="gauss-seidel", stop=0.005, **extra) -> dict:
    """src (integrator, u = 1) -> gain (k = 2): gain.y = 2 * src.y."""
    return {
        "experiment": {"stop": stop, "step": 0.001, "algorithm": algorithm},
        "components": {
            "src": {"fmu": str(test_fmus["QttIntegrator"]), "start": {"u": 1.0}},
            "gain": {"fmu": str(test_fmus["QttGain"]), "parameters": {"k": 2.0}},
        },
        "connections": ["src.y -> gain.u"],
        "record": {"variables": ["src.y", "src.count", "gain.y"]},
        **extra,
    }


def test_gauss_seidel_vs_jacobi_one_step_difference(test_fmus):
    gs = run(chain(test_fmus, "gauss-seidel"))
    jacobi = run(chain(test_fmus, "jacobi"))
    t = gs["time"]
    assert np.allclose(gs["src.y"], t) and np.allclose(jacobi["src.y"], t)
    assert np.allclose(gs["gain.y"], 2 * t)  # same step: no delay
    assert np.allclose(jacobi["gain.y"][1:], 2 * (t[1:] - 0.001))  # one step behind
    assert jacobi["gain.y"][0] == 0.0


def test_feedback_loop_is_broken_at_the_first_declared_component(test_fmus):
    data = chain(test_fmus)
    data["connections"].append("gain.y -> src.u")
    data["components"]["gain"]["parameters"]["k"] = -1.0
    data["components"]["src"]["parameters"] = {"y0": 1.0}
    system = load(data)
    result, info = simulate(system)
    assert info["order"] == ["src", "gain"] and info["delayed"] == ["gain -> src"]
    # y' = -y with y's input one step late: y_{n+1} = y_n - h * y_{n-1}... first steps:
    y = result["src.y"]
    assert y[0] == 1.0 and y[1] == pytest.approx(1.0 - 0.001)
    assert y[2] == pytest.approx(y[1] - 0.001 * y[1])


def test_multi_rate_holds_outputs(test_fmus):
    data = chain(test_fmus, stop=0.01)
    data["components"]["src"]["multiple"] = 5
    result = run(data)
    # src steps at ticks 0 and 5 over 5 base steps; its outputs are those at the end of its
    # last step, held until its next step
    assert list(result["src.count"]) == [0, 1, 1, 1, 1, 1, 2, 2, 2, 2, 2]
    assert np.allclose(result["src.y"], np.repeat([0.0, 0.005, 0.01], [1, 5, 5]))
    assert np.allclose(result["gain.y"], 2 * result["src.y"])


def test_recording_interval_and_stop_override(test_fmus):
    data = chain(test_fmus, stop=0.01)
    data["record"]["interval"] = 0.004
    result = run(data, stop=0.012)
    assert np.allclose(result["time"], [0.0, 0.004, 0.008, 0.012])
    assert result["time"][-1] == 0.012


def test_integer_boolean_connections_factor_offset_and_seed(test_fmus):
    data = {
        "experiment": {"stop": 0.003, "seed": 40},
        "components": {
            "a": {"fmu": str(test_fmus["QttIntegrator"]), "start": {"n_in": 3, "flag_in": True}},
            "b": {"fmu": str(test_fmus["QttIntegrator"]), "parameters": {"seed": 5}},
            "g": {"fmu": str(test_fmus["QttGain"])},
        },
        "connections": [
            "a.n_out -> b.n_in",
            "a.flag_out -> b.flag_in",
            {"from": "a.last_time", "to": "g.u", "factor": 10.0, "offset": 1.0},
        ],
        "record": {"variables": ["b.n_out", "b.flag_out", "g.y", "*.seed"]},
    }
    result = run(data)
    assert list(result["b.n_out"]) == [0, 12, 12, 12]  # 2 * (2 * 3)
    assert result.dtype["b.flag_out"] == np.bool_ and list(result["b.flag_out"]) == [
        False,
        True,
        True,
        True,
    ]
    assert np.allclose(result["g.y"], 10.0 * result["time"] + 1.0)
    assert list(result["a.seed"]) == [40] * 4  # experiment.seed + index 0
    assert list(result["b.seed"]) == [5] * 4  # an explicit value wins


def test_initialization_converges_along_a_chain(test_fmus):
    data = {
        "experiment": {"stop": 0.001},
        "components": {  # declared against the data flow: needs several rounds
            "g3": {"fmu": str(test_fmus["QttGain"]), "parameters": {"k": 2.0}},
            "g2": {"fmu": str(test_fmus["QttGain"]), "parameters": {"k": 5.0, "b": 1.0}},
            "g1": {"fmu": str(test_fmus["QttGain"]), "parameters": {"k": 3.0}},
            "src": {"fmu": str(test_fmus["QttIntegrator"]), "parameters": {"y0": 2.0}},
        },
        "connections": ["src.y -> g1.u", "g1.y -> g2.u", "g2.y -> g3.u"],
        "record": {"variables": ["*.y"]},
    }
    result, info = simulate(load(data))
    assert result["g3.y"][0] == 2.0 * (5.0 * (3.0 * 2.0) + 1.0)
    assert info["init_iterations"] >= 3


def test_initialization_that_does_not_converge(test_fmus):
    data = {
        "experiment": {"stop": 0.001, "init_iterations": 20},
        "components": {
            "g1": {"fmu": str(test_fmus["QttGain"]), "parameters": {"k": 2.0, "b": 1.0}},
            "g2": {"fmu": str(test_fmus["QttGain"]), "parameters": {"k": 2.0}},
        },
        "connections": ["g1.y -> g2.u", "g2.y -> g1.u"],
    }
    with pytest.raises(InitializationError, match="did not converge in 20 iterations") as info:
        run(data)
    assert "g1.u" in str(info.value) or "g2.u" in str(info.value)
    # each value still changing is shown before and after to the last digit: never "from
    # 1.69e30 to 1.69e30, by 0"
    import re

    changes = re.findall(r"\(([^ ]+) -> ([^,]+), by ([^)]+)\)", str(info.value))
    assert changes and all(old != new and float(by) != 0 for old, new, by in changes), changes
    # a contracting loop (k = 0.5) converges
    data["components"]["g1"]["parameters"]["k"] = 0.5
    data["components"]["g2"]["parameters"]["k"] = 0.5
    data["experiment"]["init_iterations"] = 200
    result = run(data, set={"record.variables": ["g1.y"]})
    assert result["g1.y"][0] == pytest.approx(1.0 / (1.0 - 0.25))


def test_events_set_inputs_parameters_and_override_connections(test_fmus):
    data = chain(test_fmus, stop=0.01)
    data["events"] = [
        {"name": "gust", "at": 0.002, "until": 0.004, "set": {"src.u": 3.0}},
        {"at": 0.006, "set": {"gain.k": 10.0}},  # tunable parameter, for good
        {"name": "dropout", "at": 0.008, "until": 0.009, "set": {"gain.u": 0.0}},
    ]
    result = run(data)
    rates = np.diff(result["src.y"]) / 0.001
    assert np.allclose(rates, [1, 1, 3, 3, 1, 1, 1, 1, 1, 1])
    # an event at t acts on the step that starts at t: seen in the row of t + step
    ratio = result["gain.y"][1:9] / result["src.y"][1:9]
    assert np.allclose(ratio, [2, 2, 2, 2, 2, 2, 10, 10])
    assert result["gain.y"][9] == 0.0  # the connection was overridden over [0.008, 0.009)
    assert result["gain.y"][10] == pytest.approx(10.0 * result["src.y"][10])


def faulty(test_fmus, mode, stop=0.01):
    return {
        "experiment": {"stop": stop},
        "components": {
            "src": {"fmu": str(test_fmus["QttIntegrator"]), "start": {"u": 1.0}},
            "bad": {
                "fmu": str(test_fmus["QttFaulty"]),
                "parameters": {"mode": mode, "fail_at": 0.004},
            },
        },
        "record": {"variables": ["src.y", "bad.y"]},
    }


@pytest.mark.parametrize(
    "mode, error, words",
    [
        (1, SlaveError, ["component bad: fmi2DoStep returned fatal", "at t = 0.004 s"]),
        (2, OutputError, ["component bad: output y is nan", "at t = 0.005 s"]),
        (3, SlaveError, ["component bad: fmi2DoStep returned discard", "at t = 0.004 s"]),
    ],
)
def test_failures_stop_with_a_clear_message_and_a_partial_result(
    test_fmus, tmp_path, mode, error, words
):
    out = tmp_path / "out"
    with pytest.raises(error) as info:
        run(faulty(test_fmus, mode), out=out)
    for word in words:
        assert word in str(info.value)
    partial = read_csv(out / "result.csv")
    assert 4 <= len(partial) <= 5 and partial["time"][-1] <= 0.004 + 1e-12
    meta = json.loads((out / "run.json").read_text())
    assert meta["status"] == "failed" and "component bad" in meta["message"]
    assert isinstance(info.value.result, np.ndarray)


@pytest.mark.parametrize(
    "mode, message",
    [
        (1, "error: component bad: fmi2DoStep returned fatal: "),
        (2, "error: component bad: output y is nan (at t = 0.005 s)"),
    ],
)
def test_cli_failure_exit_status_1(test_fmus, tmp_path, capsys, mode, message):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(faulty(test_fmus, mode)))
    code = main(["run", str(path), "--quiet", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 1, err
    assert message in err and "Traceback" not in err
    if mode == 1:  # the FMU's own message reaches the user
        assert "deliberate failure in do_step" in err
    assert len(read_csv(tmp_path / "o" / "result.csv")) == 5
    # the process survives a fatal instance: more runs work afterwards
    assert len(run(chain(test_fmus))) == 6


def test_ctrl_c_saves_what_was_recorded(test_fmus, tmp_path):
    def interrupt(tick):
        if tick >= 2000:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        simulate(load(chain(test_fmus, stop=10.0)), out=tmp_path, progress=interrupt)
    partial = read_csv(tmp_path / "result.csv")
    assert len(partial) == 2001 and partial["time"][-1] == pytest.approx(2.0)
    assert json.loads((tmp_path / "run.json").read_text())["status"] == "interrupted"


def test_run_json_names_no_path_of_this_machine(test_fmus, tmp_path):
    """An FMU outside the working directory, the config's folder and the run's (a build folder
    elsewhere) is named by its file name in run.json (its SHA-256 beside it), one inside the
    run's folder relative to it, and the config by its name: no absolute path, no ``..``."""
    configs, fmus = tmp_path / "configs", tmp_path / "out" / "fmus"
    configs.mkdir()
    fmus.mkdir(parents=True)
    data = chain(test_fmus)
    data["components"]["gain"]["fmu"] = str(shutil.copy(test_fmus["QttGain"], fmus))
    path = configs / "elsewhere.yaml"
    path.write_text(yaml.safe_dump(data))
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    text = (tmp_path / "out" / "run.json").read_text()
    record = json.loads(text)
    assert record["config"] == "elsewhere.yaml"
    assert record["fmus"]["src"]["fmu"] == "QttIntegrator.fmu"
    assert record["fmus"]["gain"]["fmu"] == "fmus/QttGain.fmu"
    assert record["resolved"]["components"]["src"]["fmu"] == "QttIntegrator.fmu"
    build = str(test_fmus["QttIntegrator"].parent)
    assert str(tmp_path) not in text and build not in text and "../" not in text


def test_result_files_and_cli_run(test_fmus, tmp_path, capsys):
    path = tmp_path / "ok.yaml"
    path.write_text(yaml.safe_dump(chain(test_fmus)))
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--set", "gain.k=3", "--stop", "0.004"]) == 0
    assert "warning: component src: unconnected inputs u, n_in, flag_in" in capsys.readouterr().err
    csv = read_csv(out / "result.csv")
    assert csv.dtype.names == ("time", "src.y", "src.count", "gain.y")
    assert np.allclose(csv["gain.y"], 3 * csv["time"]) and csv["time"][-1] == 0.004
    meta = json.loads((out / "run.json").read_text())
    assert meta["status"] == "completed" and meta["experiment"]["seed"] == 0
    assert len(meta["fmus"]["gain"]["sha256"]) == 64 and meta["versions"]["fmpy"]
    # what run.json says of time is consistent (no bound on the wall clock, which a loaded
    # machine may stretch): the simulated time, and the real-time factor it over the wall time
    assert meta["simulated_time"] == pytest.approx(0.004) and meta["ticks_done"] == 4
    assert meta["wall_time"] >= 0
    if meta["wall_time"] > 0:
        assert meta["real_time_factor"] == pytest.approx(0.004 / meta["wall_time"])
    assert meta["component_values"]["gain"]["k"] == 3


def test_cli_info(test_fmus, capsys):
    assert main(["info", str(test_fmus["QttGain"])]) == 0
    text = capsys.readouterr().out
    assert "QttGain" in text and "delay" in text and "tunable" in text


def test_a_c_fmu_not_made_with_pythonfmu(test_fmus):
    if "CGain" not in test_fmus:
        pytest.skip("no C compiler")
    data = chain(test_fmus)
    data["components"]["c"] = {"fmu": str(test_fmus["CGain"]), "parameters": {"k": 3.0}}
    data["connections"].append("gain.y -> c.u")
    data["record"]["variables"] += ["c.*"]
    result = run(data)
    assert np.allclose(result["c.y"], 6.0 * result["time"])
    assert np.allclose(result["c.t_out"][1:], result["time"][1:])


def test_quadrotor_runs_in_a_system(fmu):
    data = {
        "experiment": {"stop": 0.02},
        "components": {"plant": {"fmu": "Quadrotor"}},
        "record": {"variables": ["plant.z", "plant.vz"]},
    }
    result = run(data)
    assert len(result) == 21 and np.all(np.isfinite(result["plant.z"]))


def test_nan_in_an_output_neither_recorded_nor_connected(test_fmus):
    data = faulty(test_fmus, 2)
    data["record"] = {"variables": ["src.y"]}
    with pytest.raises(OutputError, match=r"component bad: output y is nan \(at t = 0.005 s\)"):
        run(data)
