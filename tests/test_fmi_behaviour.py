"""The project's FMUs in other hosts: what the model description says, failures that every
host sees (not only quadtrack's master), forbidden writes refused, and a C host that loads an
FMU and exits cleanly (docs/fmus.md, docs/interop.md)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
import textwrap
import xml.etree.ElementTree as ElementTree
import zipfile
from pathlib import Path

import pytest

from fmus import MODELS

ROOT = Path(__file__).resolve().parents[1]
HOST_SOURCE = ROOT / "tests" / "fmu_sources" / "c_host" / "host.c"


def description(fmu_path) -> ElementTree.Element:
    with zipfile.ZipFile(fmu_path) as archive:
        return ElementTree.fromstring(archive.read("modelDescription.xml"))


@pytest.mark.parametrize("model", sorted(MODELS))
def test_the_description_says_what_the_fmu_does(fmu, model):
    from fmpy.validation import validate_fmu

    path = fmu(model)
    assert validate_fmu(str(path)) == []
    root = description(path)
    assert root.find("DefaultExperiment").get("stepSize") == "0.001"
    variables = root.findall("ModelVariables/ScalarVariable")
    outputs = [i + 1 for i, v in enumerate(variables) if v.get("causality") == "output"]
    for i in outputs:  # calculated: no start value that the FMU would not keep
        v = variables[i - 1]
        assert v.get("initial") == "calculated" and v[0].get("start") is None, v.get("name")
    listed = root.findall("ModelStructure/Outputs/Unknown")
    assert [int(u.get("index")) for u in listed] == outputs
    assert all(u.get("dependencies") == "" for u in listed)  # no direct feedthrough
    initial = root.findall("ModelStructure/InitialUnknowns/Unknown")
    assert [int(u.get("index")) for u in initial] == outputs
    for v in variables:  # every Real has a unit, declared with its base units if SI
        if v[0].tag == "Real":
            assert v[0].get("unit"), v.get("name")
    units = {u.get("name"): u for u in root.findall("UnitDefinitions/Unit")}
    if "m" in units:
        assert units["m"].find("BaseUnit").attrib == {"m": "1"}
    if "1" in units:
        assert units["1"].find("BaseUnit").attrib == {}


def test_the_base_units_are_dimensionally_right():
    """N = kg m s-2 and the other derived units, against their definitions."""
    from fmus.fmi.description import BASE_UNITS

    def times(*units):
        out: dict[str, int] = {}
        for unit, sign in units:
            for base, power in BASE_UNITS[unit].items():
                out[base] = out.get(base, 0) + sign * power
        return {k: v for k, v in out.items() if v}

    assert BASE_UNITS["N"] == times(("kg", 1), ("m/s2", 1))
    assert BASE_UNITS["N.m"] == times(("N", 1), ("m", 1))
    assert BASE_UNITS["N.s2"] == times(("N", 1), ("s", 1), ("s", 1))
    assert BASE_UNITS["N.m.s2"] == times(("N.m", 1), ("s", 1), ("s", 1))
    assert BASE_UNITS["N.s/m"] == times(("N", 1), ("s", 1), ("m", -1))
    assert BASE_UNITS["m/s2"] == times(("m/s", 1), ("s", -1))


def run_python(code: str, timeout: int = 120) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True, text=True, timeout=timeout, cwd=ROOT,
    )  # fmt: skip


def test_a_bad_parameter_is_not_silent_in_the_fmpy_command(fmu):
    """fmpy's CLI exits non-zero, and the reason is on stderr without debug logging."""
    fmpy = shutil.which("fmpy")
    if fmpy is None:
        pytest.skip("no fmpy command on PATH")
    done = subprocess.run(
        [fmpy, "simulate", str(fmu("Quadrotor")), "--start-values", "z0", "-1", "--stop-time", "1"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert done.returncode != 0
    assert "parameter z0 = -1.0: expected >= 0" in done.stderr


def test_a_bad_parameter_is_not_silent_in_simulate_fmu(fmu):
    done = run_python(
        f"""
        import fmpy
        try:
            fmpy.simulate_fmu({str(fmu("Quadrotor"))!r}, start_values={{"m": -1.0}},
                              stop_time=0.01)
        except Exception as error:
            print("raised", type(error).__name__)
        else:
            print("completed")
        """
    )
    assert "raised FMICallException" in done.stdout, done.stderr
    assert "parameter m = -1.0: expected a finite number > 0" in done.stderr


def test_our_master_is_named_to_the_fmus_by_the_application_not_the_core(fmu):
    """The core sets no environment of its own: its single-FMU bench hosts the Quadrotor as
    any host does (the failed step fatal, the message on stderr too); with the environment
    quadtrack passes (fmus.fmi.binding.MASTER_ENVIRONMENT) it is our master's FMU (a
    discard, the message in the log only), and the variable is gone afterwards."""
    done = run_python(
        f"""
        import os
        from orchestrator.errors import SlaveError
        from orchestrator.single import simulate_single
        from quadtrack.project import environment
        for given in (None, environment()):
            try:
                simulate_single({str(fmu("Quadrotor"))!r}, 0.01, inputs={{"w1": float("nan")}},
                                environment=given)
            except SlaveError as error:
                print("caught", error, flush=True)
        print("left set:", any(name in os.environ for name in environment()))
        """
    )
    lines = done.stdout.splitlines()
    assert len(lines) == 3, (done.stdout, done.stderr)
    assert "fmi2DoStep returned fatal" in lines[0] and "input w1 is nan" in done.stderr
    discard = "fmi2DoStep returned discard: Quadrotor step at t=0 s failed: input w1 is nan"
    assert discard in lines[1]
    assert done.stderr.count("input w1 is nan") == 1  # the second: in the log only
    assert lines[2] == "left set: False"


def test_a_missing_filterpy_is_named_in_simulate_fmu(fmu):
    """The Kalman option in an environment without filterpy: the import error is reported."""
    done = run_python(
        f"""
        import sys
        sys.modules["filterpy"] = None  # as in a venv without it: importing it fails
        import fmpy
        try:
            fmpy.simulate_fmu({str(fmu("VisionEstimator"))!r}, start_values={{"flow_method": 1}},
                              stop_time=0.01)
        except Exception as error:
            print("raised", type(error).__name__)
        """
    )
    assert "raised FMICallException" in done.stdout, done.stderr
    assert "VisionEstimator initialization failed" in done.stderr and "filterpy" in done.stderr


@pytest.mark.parametrize(
    "name, when, message",
    [
        ("x", "before", "x is an output: it cannot be set"),
        ("m", "after", "m is a fixed parameter: it cannot be set after initialization"),
    ],
)
def test_writes_fmi_forbids_are_refused(fmu, name, when, message):
    done = run_python(
        f"""
        from fmpy import read_model_description, extract
        from fmpy.fmi2 import FMU2Slave
        path = {str(fmu("Quadrotor"))!r}
        md = read_model_description(path)
        vr = {{v.name: v.valueReference for v in md.modelVariables}}
        slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                          modelIdentifier=md.coSimulation.modelIdentifier, instanceName="q")
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        if {when!r} == "after":
            slave.exitInitializationMode()
        try:
            slave.setReal([vr[{name!r}]], [1.0])
        except Exception as error:
            print("refused", error)
        else:
            print("accepted")
        """
    )
    assert "refused fmi2SetReal failed with status 4 (fatal)" in done.stdout, done.stderr
    assert message in done.stderr


def _libpython() -> str | None:
    folder, name = sysconfig.get_config_var("LIBDIR"), sysconfig.get_config_var("LDLIBRARY")
    path = Path(folder or "", name or "")
    return str(path) if path.suffix == ".so" or ".so." in path.name else None


@pytest.fixture(scope="module")
def c_host(tmp_path_factory):
    compiler = shutil.which("cc") or shutil.which("gcc")
    libpython = _libpython()
    if os.name != "posix" or compiler is None or libpython is None:
        pytest.skip("needs a C compiler and a shared libpython")
    import fmpy

    host = tmp_path_factory.mktemp("host") / "host"
    subprocess.run(
        [compiler, "-O1", f"-I{Path(fmpy.__file__).parent / 'c-code'}", str(HOST_SOURCE),
         "-o", str(host), "-ldl"],
        check=True, capture_output=True,
    )  # fmt: skip
    return host, libpython


def run_in_c_host(c_host, fmu_path, steps: int, sets=()) -> subprocess.CompletedProcess:
    from fmpy import extract, read_model_description

    host, libpython = c_host
    md = read_model_description(str(fmu_path))
    folder = Path(extract(str(fmu_path)))
    identifier = md.coSimulation.modelIdentifier
    library = folder / "binaries" / "linux64" / f"{identifier}.so"
    variables = {v.name: v for v in md.modelVariables}
    args = [f"{'r' if variables[n].type == 'Real' else 'i'}:{variables[n].valueReference}:{value}"
            for n, value in sets]  # fmt: skip
    environment = {
        **os.environ,
        "LD_PRELOAD": libpython,
        "PYTHONHOME": sys.base_prefix,
        "PYTHONPATH": os.pathsep.join(p for p in sys.path if p.endswith("site-packages")),
    }
    return subprocess.run(
        [str(host), str(library), (folder / "resources").as_uri(), md.guid, str(steps), *args],
        capture_output=True, text=True, timeout=120, env=environment,
    )  # fmt: skip


def test_a_c_host_runs_an_fmu_and_exits_cleanly(c_host, fmu):
    for _ in range(3):
        done = run_in_c_host(c_host, fmu("Quadrotor"), 100, [("w1", 250.0), ("w3", 250.0)])
        assert done.returncode == 0, done.stderr[-2000:]


def test_a_c_host_with_the_kalman_option_exits_cleanly(c_host, fmu):
    """The embedded interpreter belongs to the FMU library here and imports scipy (filterpy):
    the exit-order fix lets it finalize before the extension modules' statics are gone."""
    for _ in range(5):
        done = run_in_c_host(c_host, fmu("VisionEstimator"), 50, [("flow_method", 1)])
        assert done.returncode == 0, done.stderr[-2000:]
        assert "corrupted" not in done.stderr and "Segmentation" not in done.stderr


def test_a_c_host_sees_a_bad_parameter(c_host, fmu):
    done = run_in_c_host(c_host, fmu("Quadrotor"), 10, [("z0", -1.0)])
    assert done.returncode == 3  # fmi2ExitInitializationMode returned a non-OK status
    assert "parameter z0 = -1.0: expected >= 0" in done.stderr
