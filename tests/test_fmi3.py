"""FMI 3.0: the project's FMI 3.0 builds (fmus/fmi3_adapter.py) and the master running FMI 3.0
co-simulation FMUs, ours and a foreign one in C, alone and mixed with FMI 2.0 components
(docs/fmus.md, docs/interop.md)."""

from __future__ import annotations

import json
import uuid
import xml.etree.ElementTree as ElementTree
import zipfile
from pathlib import Path

import numpy as np
import pytest

from fmus import MODELS
from fmus.fmi.build import fmu_path, source_hash, stored_hash
from orchestrator.errors import SlaveError, ValidationError
from orchestrator.simulation import run as run_core
from quadtrack.cli import main

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "configs" / "paper.yaml"


@pytest.fixture(scope="session")
def fmu3():
    """``fmu3("Quadrotor")`` -> path of the up-to-date FMI 3.0 build."""
    return lambda name: fmu_path(name, fmi=3)


@pytest.fixture
def c3(test_fmus):
    if "C3Types" not in test_fmus:
        pytest.skip("no C compiler")
    return str(test_fmus["C3Types"])


def _root(path) -> ElementTree.Element:
    with zipfile.ZipFile(path) as archive:
        return ElementTree.fromstring(archive.read("modelDescription.xml"))


@pytest.mark.parametrize("model", sorted(MODELS))
def test_every_fmi3_build_validates_and_runs_in_fmpy_as_its_fmi2_build(fmu, fmu3, model):
    """Zero fmpy problems, and fmpy.simulate_fmu gives the FMI 2.0 build's numbers exactly
    (the same model code behind both adapters)."""
    from fmpy import simulate_fmu
    from fmpy.validation import validate_fmu

    path = fmu3(model)
    assert validate_fmu(str(path)) == []
    runs = [
        simulate_fmu(str(p), stop_time=0.05, output_interval=0.001, validate=False)
        for p in (fmu(model), path)
    ]
    assert runs[0].dtype.names == runs[1].dtype.names
    for name in runs[0].dtype.names:
        assert np.array_equal(runs[0][name], runs[1][name]), name


def test_the_fmi3_description_says_what_the_fmi2_one_says(fmu, fmu3):
    two, three = _root(fmu("Quadrotor")), _root(fmu3("Quadrotor"))
    assert three.get("fmiVersion") == "3.0"
    digest = stored_hash(fmu3("Quadrotor"))
    assert digest == source_hash("Quadrotor", fmi=3) != source_hash("Quadrotor")
    # reproducible: derived from the sources' hash (pythonfmu3 would draw a fresh uuid1)
    token = uuid.uuid5(uuid.NAMESPACE_URL, f"quadtrack/fmi3/Quadrotor/{digest}")
    assert three.get("instantiationToken") == str(token)
    assert three.find("CoSimulation").get("canHandleVariableCommunicationStepSize") == "true"
    assert three.find("DefaultExperiment").get("stepSize") == "0.001"
    old = {v.get("name"): v for v in two.findall("ModelVariables/ScalarVariable")}
    new = {v.get("name"): v for v in three.find("ModelVariables")}
    assert set(new) == set(old) | {"time"}
    assert new["time"].get("causality") == "independent"
    kinds = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
    for name, v in old.items():
        w = new[name]
        assert w.tag == kinds[v[0].tag], name
        for key in ("causality", "variability", "initial", "description"):
            assert w.get(key) == v.get(key), (name, key)
        assert w.get("unit") == v[0].get("unit") and w.get("start") == v[0].get("start"), name
    outputs = {w.get("valueReference") for w in new.values() if w.get("causality") == "output"}
    listed = three.findall("ModelStructure/Output")
    assert {u.get("valueReference") for u in listed} == outputs
    assert all(u.get("dependencies") == "" for u in listed)
    units = {u.get("name") for u in three.findall("UnitDefinitions/Unit")}
    assert units == {u.get("name") for u in two.findall("UnitDefinitions/Unit")} | {"s"}


def test_the_paper_mission_from_fmi3_builds_writes_the_fmi2_result_bytes(tmp_path):
    """``quadtrack run configs/paper.yaml --fmi 3``: result.csv byte for byte (2 s)."""
    for fmi in ("2", "3"):
        assert main(["run", str(PAPER), "--stop", "2", "--quiet", "--fmi", fmi,
                     "--out", str(tmp_path / fmi)]) == 0  # fmt: skip
    two, three = ((tmp_path / f / "result.csv").read_bytes() for f in ("2", "3"))
    assert two == three and two.count(b"\n") == 202
    info = json.loads((tmp_path / "3" / "run.json").read_text())
    assert info["status"] == "completed"


def test_fmi2_and_fmi3_builds_of_one_model_mix_in_one_system(fmu, fmu3):
    """Both builds side by side in one process and one system, FMI 2.0 feeding FMI 3.0."""
    system = {
        "experiment": {"stop": 0.2, "step": 0.001},
        "components": {
            "t2": {"fmu": str(fmu("GroundTarget"))},
            "t3": {"fmu": str(fmu3("GroundTarget")), "parameters": {"speed": 2.0}},
            "w3": {"fmu": str(fmu3("Wind"))},
        },
        "connections": [],
        "record": {"variables": ["t2.xt", "t3.xt", "w3.*"]},
    }
    result = run_core(system)
    assert "w3.time" not in result.dtype.names  # the independent variable is not recorded
    assert result["t3.xt"][-1] - 8.0 == pytest.approx(2 * (result["t2.xt"][-1] - 8.0), rel=1e-3)


def test_a_failed_initialization_of_an_fmi3_build_is_one_error(fmu3, tmp_path, capsys):
    status = main(["run", str(PAPER), "--stop", "0.01", "--quiet", "--fmi", "3",
                   "--set", "uav.z0=-1", "--out", str(tmp_path / "out")])  # fmt: skip
    err = capsys.readouterr().err
    assert status == 1
    assert "fmi3ExitInitializationMode" in err and "parameter z0 = -1.0" in err


def test_a_failed_fmi3_step_returns_error_in_fmpy_and_logs_why(fmu3):
    """Outside the master: fmi3Error (not fatal), and the message reaches fmpy's logger."""
    from fmpy import simulate_fmu
    from fmpy.fmi1 import FMICallException

    messages = []
    with pytest.raises(FMICallException) as error:
        simulate_fmu(
            str(fmu3("Quadrotor")), stop_time=0.01, output_interval=0.001, validate=False,
            start_values={"z0": -1.0},
            logger=lambda *args: messages.append(args[-1].decode()),
        )  # fmt: skip
    assert error.value.status == 3  # fmi3Error
    assert any("parameter z0 = -1.0" in m for m in messages)


# -- a foreign FMI 3.0 FMU (C) -------------------------------------------------------------

OUTPUTS = ["x", "y32", "steps", "tick8", "big", "ubig", "positive", "label_length"]


def _same(ours, theirs) -> None:
    """The outputs alike: integers and Booleans exactly, floats to an ulp of fmpy's step
    (fmpy steps by differences of its output times, we by exactly 1 ms)."""
    for name in OUTPUTS:
        a, b = ours[f"c.{name}"][1:], theirs[name][1:]
        if name in ("x", "y32"):
            assert np.allclose(a, b, rtol=1e-6 if name == "y32" else 1e-13, atol=0), name
        else:
            assert np.array_equal(a, b), name


def _c3_system(c3, **components) -> dict:
    return {
        "experiment": {"stop": 0.01, "step": 0.001},
        "components": {
            "c": {
                "fmu": c3,
                "parameters": {"label": "hello", "gain": 1.5},
                "start": {"u": 1.0, "n16": -7, "u32": 0.25},
            },  # fmt: skip
            **components,
        },
        "connections": [],
        "record": {"variables": ["c.*"]},
    }


def _simulate_fmu(c3, inputs=None):
    from fmpy import simulate_fmu

    return simulate_fmu(
        c3, stop_time=0.01, output_interval=0.001, output=OUTPUTS, input=inputs,
        start_values={"label": "hello", "gain": 1.5, "u": 1.0, "n16": -7, "u32": 0.25},
    )  # fmt: skip


def test_a_c_fmi3_fmu_gives_the_results_of_fmpy_simulate_fmu(c3):
    ours = run_core(_c3_system(c3))
    theirs = _simulate_fmu(c3)
    _same(ours, theirs)
    assert ours["c.label_length"][-1] == 5 and ours["c.steps"][-1] == 10
    assert ours["c.big"][-1] == 10 * 10**10 - 7 and ours["c.tick8"][-1] == -40
    assert "c.blob" not in ours.dtype.names and "c.time" not in ours.dtype.names


def test_a_float64_output_that_overflows_is_named_as_a_real_one_is(c3):
    """The master's NaN/inf check covers FMI 3.0's Float64 outputs (FMI 2.0's Real): x' =
    gain u overflows to inf in the first step (at the step size 1 ms: 1e308 * 1e308 * 1e-3)."""
    from orchestrator.errors import OutputError

    system = _c3_system(c3)
    system["components"]["c"]["parameters"]["gain"] = 1.0e308
    system["components"]["c"]["start"]["u"] = 1.0e308
    system["record"] = {"variables": ["c.steps"]}  # x neither recorded nor connected
    with pytest.raises(OutputError, match=r"component c: output x is inf \(at t = 0.001 s\)"):
        run_core(system)


def test_a_c_fmi3_fmu_mixed_with_fmi2_components(c3, test_fmus):
    """An FMI 2.0 C FMU feeds the FMI 3.0 one (Real -> Float64) and the FMI 3.0 outputs feed
    FMI 2.0 inputs back (Float64 -> Real, Float32 -> Real); c's outputs are those of
    fmpy.simulate_fmu given the inputs c saw."""
    system = _c3_system(
        c3,
        g=({"fmu": str(test_fmus["CGain"]), "parameters": {"k": 3.0}, "start": {"u": 0.5}}),
        back=({"fmu": str(test_fmus["CGain"])}),
    )
    system["connections"] = ["g.y -> c.u", "c.y32 -> back.u"]
    system["record"]["variables"] += ["back.y"]
    ours = run_core(system)
    assert ours["c.u"][-1] == 1.5  # from g: 3 * 0.5
    table = np.array(list(zip(ours["time"], ours["c.u"])), [("time", float), ("u", float)])
    theirs = _simulate_fmu(c3, inputs=table)
    _same(ours, theirs)
    # Gauss-Seidel: back steps after c, with c's Float32 output of the same step, exactly
    assert ours["back.y"][-1] == ours["c.y32"][-1] and ours["back.y"][-1] != 0.0


def test_fmi3_types_connect_only_into_types_that_hold_them(c3, test_fmus):
    system = _c3_system(c3, d={"fmu": c3})
    system["connections"] = ["c.x -> d.u32", "c.blob -> d.u", "c.tick8 -> d.n16"]
    with pytest.raises(ValidationError) as error:
        run_core(system)
    text = str(error.value)
    assert "type mismatch: c.x is Float64, d.u32 is Float32 (a Float32 cannot hold" in text
    assert "c.blob is a Binary variable: not supported by this master" in text
    assert "tick8" not in text  # an Int8 fits an Int16
    system["connections"] = ["c.steps -> d.n16"]  # UInt16 into Int16: refused
    with pytest.raises(ValidationError, match="c.steps is UInt16, d.n16 is Int16"):
        run_core(system)
    system["connections"] = []
    system["components"]["c"]["start"] = {"n16": 40000}
    with pytest.raises(ValidationError, match=r"expected an Int16 in \[-32768, 32767\]"):
        run_core(system)


def test_an_fmi3_system_travels_as_ssp_and_runs_back(c3, test_fmus, tmp_path):
    from orchestrator.config import load
    from orchestrator.ssp.writer import export_ssp

    system = _c3_system(c3, back={"fmu": str(test_fmus["CGain"])})
    system["connections"] = ["c.x -> back.u"]
    system["record"]["variables"] += ["back.y"]
    path = export_ssp(load(system), tmp_path / "c3.ssp")
    with zipfile.ZipFile(path) as archive:
        ssd = archive.read("SystemStructure.ssd").decode()
    assert 'name="x" kind="output"><ssc:Real' in ssd.replace("\n", "").replace("  ", "")
    again = run_core(path)
    direct = run_core(system)
    for name in ("c.x", "c.steps", "back.y"):
        assert np.array_equal(again[name], direct[name]), name


def test_info_shows_both_versions(fmu3, capsys):
    assert main(["info", "Quadrotor", "--fmi", "3"]) == 0
    out = capsys.readouterr().out
    assert "(FMI 3.0, PythonFMU3" in out and "Float64" in out and "independent" in out
    assert main(["info", "Quadrotor"]) == 0
    assert "(FMI 2.0" in capsys.readouterr().out


def test_an_unsupported_fmi_version_is_refused_in_one_line(tmp_path, fmu3):
    source = zipfile.ZipFile(fmu3("Wind"))
    with source, zipfile.ZipFile(tmp_path / "x.fmu", "w") as out:
        for item in source.infolist():
            data = source.read(item)
            if item.filename == "modelDescription.xml":
                data = data.replace(b'fmiVersion="3.0"', b'fmiVersion="4.0"')
            out.writestr(item, data)
    with pytest.raises(ValidationError, match=r"FMI version 4.0, expected 2.0 or 3.0"):
        run_core(
            {"experiment": {"stop": 0.01}, "components": {"w": {"fmu": str(tmp_path / "x.fmu")}}}
        )


def test_a_slave_of_an_fmi3_fmu_names_fmi3_functions(c3):
    from orchestrator.fmi.slave import Slave
    from orchestrator.fmi.versions import FMI3

    slave = Slave("c", c3)
    assert slave.fmi is FMI3
    slave.instantiate()
    try:
        with pytest.raises(SlaveError, match="fmi3SetFloat64"):
            slave.set_values({"x": 1.0})  # an output: the C FMU refuses it
    finally:
        slave.free()


def test_the_independent_time_reads_with_the_model_float64s(fmu3):
    """fmi3GetFloat64 of ``time`` alone, or among the model's variables (the adapter's slow
    path: the fast one serves the model's variables only), after two steps of 1 ms."""
    from orchestrator.fmi.slave import open_slave

    slave = open_slave("uav", fmu3("Quadrotor"))
    slave.instantiate()
    try:
        slave.setup(0.0, None)
        slave.enter_initialization()
        slave.exit_initialization()
        slave.do_step(0.0, 0.001)
        slave.do_step(0.001, 0.001)
        both = slave.get_values(["z", "time", "x"])
        assert both["time"] == 0.002 and both == {**slave.get_values(["z", "x"]), "time": 0.002}
        assert slave.get_values(["time"]) == {"time": 0.002}
    finally:
        slave.free()


def _have_ecos() -> bool:
    try:
        import ecospy  # noqa: F401  (ecos's C++ library needs Debian's libtbb12)
    except (ImportError, OSError):  # pragma: no cover - .ci/run installs both
        return False
    return True


@pytest.mark.skipif(not _have_ecos(), reason="ecospy cannot be loaded (libtbb12?)")
def test_every_fmi3_build_runs_alone_in_ecos(fmu3, tmp_path):
    """All eight FMI 3.0 builds side by side in one SSP, unconnected (each alone, with its
    default parameters), in ecos's own process: the first Real output of each as ours."""
    import subprocess
    import sys

    from fmpy import read_model_description

    from orchestrator.config import load
    from orchestrator.ssp.writer import export_ssp

    components, names = {}, []
    for model in sorted(MODELS):
        path = fmu3(model)
        components[model.lower()] = {"fmu": str(path)}
        first = next(v.name for v in read_model_description(str(path)).modelVariables
                     if v.causality == "output" and v.type == "Float64")  # fmt: skip
        names.append(f"{model.lower()}.{first}")
    system = {"experiment": {"stop": 0.1, "step": 0.001, "algorithm": "jacobi"},
              "components": components, "record": {"variables": names}}  # fmt: skip
    ssp = export_ssp(load(system), tmp_path / "alone.ssp")
    out = tmp_path / "ecos.json"
    done = subprocess.run(
        [sys.executable, "-m", "orchestrator.interop", "ecos-ssp", str(ssp), "--stop", "0.1",
         "--every", "10", *[a for n in names for a in ("--var", n)], "--out", str(out)],
        cwd=ROOT, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-2000:]
    theirs = json.loads(out.read_text())
    ours = run_core(system)
    for name in names:
        assert np.allclose(theirs[name], ours[name][10::10], rtol=1e-9, atol=1e-12), name
