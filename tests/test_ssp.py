"""SSP 1.0 export and import: schema validity (fmpy's copies of the SSP 1.0 XSDs), round trip
through orchestrator.config.load, what libcosim reads (step size hints, parameter sets), the
CLI (export-ssp, run FILE.ssp), and one-line errors for broken archives."""

import zipfile
from pathlib import Path

import fmpy
import pytest
from lxml import etree

from orchestrator.errors import ConfigError
from orchestrator.ssp.names import NS, step_size_hint
from orchestrator.ssp.reader import read_ssp
from quadtrack import load
from quadtrack.cli import main
from quadtrack.project import export_ssp

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "configs" / "paper.yaml"
SCHEMA = Path(fmpy.__file__).parent / "ssp" / "schema"

SMALL = {
    "experiment": {"stop": 0.2, "step": 0.001, "seed": 3, "algorithm": "jacobi"},
    "components": {
        "uav": {"fmu": "Quadrotor", "parameters": {"m": 0.7, "z0": 2.0}, "start": {"w1": 10.0}},
        "camera": {"fmu": "Camera", "multiple": 33, "parameters": {"pixel_noise": 0.5}},
    },
    "connections": [
        "uav.x -> camera.x",
        "uav.y -> camera.y",
        {"from": "uav.z", "to": "camera.z", "factor": 2.0, "offset": -0.05},
        "uav.psi -> camera.psi",
    ],
    "record": {"variables": ["uav.z", "camera.u?"], "interval": 0.01},
}


def schema(name):
    return etree.XMLSchema(etree.parse(str(SCHEMA / name)))


@pytest.fixture(scope="module")
def paper_ssp(tmp_path_factory):
    return export_ssp(PAPER, tmp_path_factory.mktemp("ssp") / "paper.ssp", stop=3.0)


def test_export_validates_against_the_ssp_1_0_schemas(paper_ssp):
    with zipfile.ZipFile(paper_ssp) as zf:
        names = zf.namelist()
        ssd = etree.fromstring(zf.read("SystemStructure.ssd"))
        ssd_schema = schema("SystemStructureDescription.xsd")
        assert ssd_schema.validate(ssd), ssd_schema.error_log
        ssv_schema = schema("SystemStructureParameterValues.xsd")
        ssvs = [n for n in names if n.endswith(".ssv")]
        assert ssvs
        for name in ssvs:
            ssv = etree.fromstring(zf.read(name))
            assert ssv_schema.validate(ssv), (name, ssv_schema.error_log)
    # the realistic suite's eight models (paper.yaml: the six of the paper, the attitude
    # estimator and the altimeter), each archived once
    assert sorted(n for n in names if n.endswith(".fmu")) == [
        f"resources/{m}.fmu"
        for m in sorted(["Altimeter", "AttitudeEstimator", "Camera", "GroundTarget",
                         "MissionGuidance", "Quadrotor", "SlidingModeController",
                         "VisionEstimator"])  # fmt: skip
    ]
    # fmpy's own reader (it validates against the same schema) sees the system
    from fmpy.ssp.ssd import read_ssd

    ssd_obj = read_ssd(str(paper_ssp))
    names = [c.name for c in ssd_obj.system.elements]
    assert names == ["uav", "target", "camera", "vision", "guidance", "controller", "ahrs",
                     "altimeter"]  # fmt: skip
    assert len(ssd_obj.system.connections) == len(load(PAPER).connections)
    uav = ssd_obj.system.elements[0]
    values = {p.name: p.value for p in uav.parameterBindings[0].parameterValues[0].parameters}
    assert float(values["m"]) == 0.7475 and values["seed"] == "7"  # the seed travels


def test_default_experiment_carries_the_osp_base_step(paper_ssp):
    with zipfile.ZipFile(paper_ssp) as zf:
        ssd = etree.fromstring(zf.read("SystemStructure.ssd"))
    default = ssd.find("ssd:DefaultExperiment", NS)
    assert float(default.get("startTime")) == 0.0 and float(default.get("stopTime")) == 3.0
    fixed = default.find(
        "ssd:Annotations/ssc:Annotation[@type='com.opensimulationplatform']"
        "/osp:Algorithm/osp:FixedStepAlgorithm",
        NS,
    )
    assert float(fixed.get("baseStepSize")) == 0.001


@pytest.mark.parametrize("step", [1e-3, 5e-4, 1e-4, 2e-3, 0.01])
def test_step_size_hint_gives_libcosims_decimation_exactly(step):
    # libcosim: to_duration truncates seconds to integer nanoseconds; factor = hint // base
    base = int(step * 1e9)
    for multiple in range(1, 400):
        hint = step_size_hint(multiple, step)
        assert int(hint * 1e9) // base == multiple
        assert int(hint * 1e9) % base == 0  # no "effective step size" warning either


def test_round_trip_keeps_components_values_multiples_and_transformations(tmp_path):
    original = load(SMALL)
    path = export_ssp(SMALL, tmp_path / "small.ssp")
    with zipfile.ZipFile(path) as zf:
        ssd = etree.fromstring(zf.read("SystemStructure.ssd"))
    camera = ssd.find("ssd:System/ssd:Elements/ssd:Component[@name='camera']", NS)
    hint = camera.find("ssd:Annotations/ssc:Annotation/osp:StepSizeHint", NS)
    assert float(hint.get("value")) == pytest.approx(0.033)
    linear = ssd.findall("ssd:System/ssd:Connections/ssd:Connection/ssc:LinearTransformation", NS)
    assert [(float(t.get("factor")), float(t.get("offset"))) for t in linear] == [(2.0, -0.05)]

    data = read_ssp(path)
    assert data["components"]["uav"]["parameters"]["m"] == 0.7
    assert data["components"]["uav"]["start"] == {"w1": 10.0}  # an input: a start value
    back = load(path)
    assert back.experiment == original.experiment
    for a, b in zip(original.components, back.components):
        assert (a.name, a.multiple, dict(a.values)) == (b.name, b.multiple, dict(b.values))
        assert a.description.guid == b.description.guid
    assert [(c.source.full, c.target.full, c.factor, c.offset) for c in back.connections] == [
        (c.source.full, c.target.full, c.factor, c.offset) for c in original.connections
    ]
    assert [v.full for v in back.record] == [v.full for v in original.record]
    assert back.record_every == original.record_every


def test_read_ssp_from_another_tool_inline_parameter_set(tmp_path, fmu):
    """A minimal SSD as other tools write it: inline ssv:ParameterSet, no quadtrack
    annotation, no stop time (given on the command line)."""
    ssd = f"""<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="other"
    xmlns:ssd="{NS["ssd"]}" xmlns:ssc="{NS["ssc"]}" xmlns:ssv="{NS["ssv"]}">
  <ssd:System name="root">
    <ssd:Elements>
      <ssd:Component name="target" source="resources/t.fmu">
        <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
          <ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>
            <ssv:Parameter name="speed"><ssv:Real value="2.5"/></ssv:Parameter>
            <ssv:Parameter name="motion"><ssv:Integer value="1"/></ssv:Parameter>
          </ssv:Parameters></ssv:ParameterSet>
        </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
      </ssd:Component>
    </ssd:Elements>
  </ssd:System>
</ssd:SystemStructureDescription>"""
    path = tmp_path / "other.ssp"
    with zipfile.ZipFile(path, "w") as zf:
        zf.writestr("SystemStructure.ssd", ssd)
        zf.write(fmu("GroundTarget"), "resources/t.fmu")
    system = load(path, stop=0.5)
    assert dict(system.component("target").values) == {"speed": 2.5, "motion": 1, "seed": 0}
    assert system.experiment.step == 0.001 and system.experiment.algorithm == "gauss-seidel"


def _archive(tmp_path, ssd: str | None, extra=()):
    path = tmp_path / "bad.ssp"
    with zipfile.ZipFile(path, "w") as zf:
        if ssd is not None:
            zf.writestr("SystemStructure.ssd", ssd)
        for name, data in extra:
            zf.writestr(name, data)
    return path


def _ssd(body: str) -> str:
    return (
        f'<ssd:SystemStructureDescription version="1.0" name="x" xmlns:ssd="{NS["ssd"]}" '
        f'xmlns:ssc="{NS["ssc"]}" xmlns:ssv="{NS["ssv"]}" xmlns:osp="{NS["osp"]}">'
        f"{body}</ssd:SystemStructureDescription>"
    )


@pytest.mark.parametrize(
    "ssd, extra, expected",
    [
        (None, (), "SystemStructure.ssd: missing"),
        ("<ssd:Sys", (), "XML syntax error"),
        (_ssd(""), (), "missing ssd:System"),
        (_ssd('<ssd:System name="s"><ssd:Elements><ssd:Component name="a" '
              'source="resources/none.fmu"/></ssd:Elements></ssd:System>'), (),
         "ssd:Component 'a': source 'resources/none.fmu': no such file in the archive"),
        (_ssd('<ssd:System name="s"><ssd:Elements><ssd:Component name="a" '
              'source="../../etc/passwd"/></ssd:Elements></ssd:System>'), (),
         "expected a path inside the archive"),
        (_ssd('<ssd:System name="s"><ssd:Elements><ssd:System name="inner"/>'
              "</ssd:Elements></ssd:System>"), (), "nested systems are not supported"),
        (_ssd('<ssd:System name="s"><ssd:Connections><ssd:Connection startElement="a" '
              'startConnector="x" endElement="b" endConnector="y"/></ssd:Connections>'
              "</ssd:System>"), (), "ssd:Connection[1]: startElement 'a' is not a component"),
        (_ssd('<ssd:System name="s"/><ssd:DefaultExperiment startTime="zero"/>'), (),
         "ssd:DefaultExperiment: attribute startTime: expected a number, got 'zero'"),
    ],
)  # fmt: skip
def test_broken_archives_give_one_line_errors(tmp_path, ssd, extra, expected):
    path = _archive(tmp_path, ssd, extra)
    with pytest.raises(ConfigError) as info:
        load(path)
    message = str(info.value)
    assert "\n" not in message and str(path) in message and expected in message


def test_not_a_zip_and_unsafe_entries(tmp_path):
    bad = tmp_path / "junk.ssp"
    bad.write_text("not a zip")
    with pytest.raises(ConfigError, match="not a zip archive"):
        load(bad)
    path = tmp_path / "slip.ssp"
    with zipfile.ZipFile(path, "w") as zf:
        zf.writestr("../evil.ssd", "x")
    with pytest.raises(ConfigError, match=r"unsafe archive entry '\.\./evil\.ssd'"):
        load(path)


def test_ssp_problems_name_the_ssp_file(tmp_path):
    data = read_ssp(export_ssp(SMALL, tmp_path / "a.ssp"))
    assert set(data) == {"experiment", "components", "connections", "record"}
    # a connection to a variable the FMU does not have: found by the checker, named by file
    with zipfile.ZipFile(tmp_path / "a.ssp") as zf:
        members = {n: zf.read(n) for n in zf.namelist()}
    members["SystemStructure.ssd"] = members["SystemStructure.ssd"].replace(
        b'endConnector="psi"', b'endConnector="psy"'
    )
    with zipfile.ZipFile(tmp_path / "b.ssp", "w") as zf:
        for name, blob in members.items():
            zf.writestr(name, blob)
    with pytest.raises(ConfigError) as info:
        load(tmp_path / "b.ssp")
    assert f"{tmp_path / 'b.ssp'}: connections.3: component camera has no variable 'psy'" in str(
        info.value
    )


def test_cli_export_ssp_then_run_the_ssp(tmp_path, capsys):
    ssp = tmp_path / "paper.ssp"
    assert main(["export-ssp", str(PAPER), "-o", str(ssp), "--stop", "0.05"]) == 0
    assert "SSP written" in capsys.readouterr().out
    out = tmp_path / "run"
    assert main(["run", str(ssp), "--out", str(out), "--quiet"]) == 0
    assert (out / "result.csv").is_file()
    from fmpy.util import read_csv

    result = read_csv(str(out / "result.csv"))
    assert result["time"][-1] == pytest.approx(0.05)
    assert main(["export-ssp", str(PAPER), "-o", str(tmp_path / "x.zip")]) == 2
    assert "expected a file name ending in .ssp" in capsys.readouterr().err


def test_entry_names_are_plain_whatever_the_model_is_called(tmp_path, test_fmus):
    """A model named "Van der Pol oscillator" is stored as resources/Van_der_Pol_oscillator.fmu
    (strict URI readers reject spaces), and every parameter set has the one name."""
    from orchestrator.ssp.names import PARAMETER_SET, entry_name

    assert entry_name("Van der Pol oscillator") == "Van_der_Pol_oscillator"
    assert entry_name("a/b:c\\d é") == "a_b_c_d__"
    if "CGain" not in test_fmus:
        pytest.skip("no C compiler")
    fmu = tmp_path / "vdp.fmu"
    with zipfile.ZipFile(test_fmus["CGain"]) as src, zipfile.ZipFile(fmu, "w") as out:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "modelDescription.xml":
                data = data.replace(b'modelName="CGain"', b'modelName="Van der Pol oscillator"')
            out.writestr(item, data)
    config = {
        "experiment": {"stop": 0.002},
        "components": {"my-gain": {"fmu": str(fmu), "parameters": {"k": 2.0}}},
    }
    path = export_ssp(config, tmp_path / "vdp.ssp")
    with zipfile.ZipFile(path) as zf:
        names = zf.namelist()
        ssv = etree.fromstring(zf.read("resources/my-gain.ssv"))
    assert "resources/Van_der_Pol_oscillator.fmu" in names
    assert ssv.get("name") == PARAMETER_SET
    assert load(path).component("my-gain").values == (("k", 2.0),)


def _valid(ssp: Path) -> None:
    """Every document of ``ssp`` valid against fmpy's copies of the SSP 1.0 schemas."""
    with zipfile.ZipFile(ssp) as zf:
        for name in zf.namelist():
            schemas = {".ssd": "SystemStructureDescription.xsd",
                       ".ssv": "SystemStructureParameterValues.xsd"}  # fmt: skip
            kind = schemas.get(Path(name).suffix)
            if kind:
                checker = schema(kind)
                assert checker.validate(etree.fromstring(zf.read(name))), (name, checker.error_log)


def test_an_enumeration_exports_valid_and_runs_back_the_same(tmp_path, test_fmus):
    """An Enumeration connector names its type (declared in ssd:Enumerations with its items),
    an Enumeration parameter is written as its item's name: the archive passes the SSP 1.0
    schemas and runs to the config's own result."""
    if "CEnum" not in test_fmus:
        pytest.skip("no C compiler")
    from orchestrator.simulation import load as core_load
    from orchestrator.simulation import run as core_run

    config = {
        "experiment": {"stop": 0.005, "step": 0.001},
        "components": {"a": {"fmu": str(test_fmus["CEnum"]), "parameters": {"mode": "negate"},
                             "start": {"u": 1.5}},
                       "b": {"fmu": str(test_fmus["CEnum"])}},
        "connections": ["a.y -> b.u", "a.mode_out -> b.mode_in"],
        "record": {"variables": ["a.y", "b.y", "b.mode_out"]},
    }  # fmt: skip
    ssp = export_ssp(config, tmp_path / "enum.ssp")
    _valid(ssp)
    with zipfile.ZipFile(ssp) as zf:
        ssd = etree.fromstring(zf.read("SystemStructure.ssd"))
        a_ssv = zf.read("resources/a.ssv")
    items = ssd.findall("ssd:Enumerations/ssc:Enumeration[@name='Mode']/ssc:Item", NS)
    assert [(i.get("name"), i.get("value")) for i in items] == [("double", "1"), ("negate", "2")]
    assert b'<ssv:Enumeration value="negate"/>' in a_ssv
    assert dict(core_load(ssp).component("a").values)["mode"] == 2
    from_yaml, from_ssp = core_run(config), core_run(ssp)
    for name in ("a.y", "b.y", "b.mode_out"):
        assert list(from_yaml[name]) == list(from_ssp[name]), name
    assert from_ssp["a.y"][-1] == -1.5  # negate: the item's value, not the first item's


def test_an_integer_beyond_32_bits_is_not_exported_as_an_xs_int():
    """SSP 1.0's ssv:Integer is an xs:int: an Int64 value beyond it is refused in one line
    (written, it would fail the schema or wrap around)."""
    from types import SimpleNamespace

    from orchestrator.ssp.writer import _parameter_set
    from orchestrator.structure import Variable

    var = Variable("c", "big", "Int64", "parameter", "fixed", 1)
    comp = SimpleNamespace(name="c", values=(("big", 2**40),), variables={"big": var})
    with pytest.raises(ConfigError, match=r"components.c.big: 1099511627776 does not fit an "
                       r"SSP 1.0 integer \(32 bits"):  # fmt: skip
        _parameter_set(comp)
    comp.values = (("big", 2**31 - 1),)
    assert b'<ssv:Integer value="2147483647"/>' in _parameter_set(comp)


def test_an_ssp_run_writes_its_own_folder_not_the_yaml_runs(tmp_path, monkeypatch):
    """``quadtrack run paper.ssp`` (no --out) writes runs/paper_ssp/: a YAML run in
    runs/paper/ keeps its files."""
    ssp = export_ssp(SMALL, tmp_path / "paper.ssp", stop=0.05)
    monkeypatch.chdir(tmp_path)
    yaml_run = tmp_path / "runs" / "paper"
    yaml_run.mkdir(parents=True)
    (yaml_run / "animation.gif").write_bytes(b"GIF89a")
    assert main(["run", str(ssp), "--quiet"]) == 0
    assert (tmp_path / "runs" / "paper_ssp" / "result.csv").is_file()
    assert sorted(p.name for p in yaml_run.iterdir()) == ["animation.gif"]
