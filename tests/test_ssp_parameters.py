"""System parameters in SSP 1.0 (orchestrator/ssp/parameters.py): the export's system
parameter connectors, system-level bindings and mapping valid against the SSP schemas
(fmpy's copies), the round trip through the reader, and the connection form other tools
write."""

import zipfile
from pathlib import Path

import fmpy
import pytest
from lxml import etree

from orchestrator.errors import ConfigError, ValidationError
from orchestrator.ssp.names import NS
from orchestrator.ssp.reader import read_ssp
from quadtrack import load
from quadtrack.project import export_ssp

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "configs" / "paper.yaml"
SCHEMA = Path(fmpy.__file__).parent / "ssp" / "schema"
SET = ["parameters.target_half_side=0.25", "parameters.camera_mount_z=-0.08"]


def schema(name):
    return etree.XMLSchema(etree.parse(str(SCHEMA / name)))


def standalone(element):
    """An inline element as a document of its own (the SSD schema checks inline parameter
    sets and mappings laxly: validate them with their own schemas)."""
    return etree.fromstring(etree.tostring(element))


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    path = export_ssp(PAPER, tmp_path_factory.mktemp("ssp") / "paper.ssp", SET, stop=0.05)
    with zipfile.ZipFile(path) as zf:
        members = {n: zf.read(n) for n in zf.namelist()}
    return path, members, etree.fromstring(members["SystemStructure.ssd"])


def test_the_export_writes_system_parameters_valid_against_the_schemas(exported):
    _path, members, ssd = exported
    ssd_schema = schema("SystemStructureDescription.xsd")
    assert ssd_schema.validate(ssd), ssd_schema.error_log
    system = ssd.find("ssd:System", NS)
    connectors = {c.get("name"): c for c in system.findall("ssd:Connectors/ssd:Connector", NS)}
    lengths = {"target_half_side", "camera_mount_z"}  # the intrinsics besides (their own units)
    assert lengths <= set(connectors)
    for c in (connectors[name] for name in lengths):
        assert c.get("kind") == "parameter" and c.find("ssc:Real", NS).get("unit") == "m"
    units = ssd.findall("ssd:Units/ssc:Unit", NS)
    assert ("m", {"m": "1"}) in [(u.get("name"), dict(u.find("ssc:BaseUnit", NS).attrib))
                                 for u in units]  # fmt: skip
    binding = system.find("ssd:ParameterBindings/ssd:ParameterBinding", NS)
    pset = binding.find("ssd:ParameterValues/ssv:ParameterSet", NS)
    ssv_schema = schema("SystemStructureParameterValues.xsd")
    assert ssv_schema.validate(standalone(pset)), ssv_schema.error_log
    values = {p.get("name"): p.find("ssv:Real", NS).get("value")
              for p in pset.findall("ssv:Parameters/ssv:Parameter", NS)
              if p.get("name") in lengths}  # fmt: skip
    assert values == {"target_half_side": "0.25", "camera_mount_z": "-0.08"}
    mapping = binding.find("ssd:ParameterMapping", NS)[0]
    ssm_schema = schema("SystemStructureParameterMapping.xsd")
    assert ssm_schema.validate(standalone(mapping)), ssm_schema.error_log
    entries = [(e.get("source"), e.get("target"), e.find("ssc:LinearTransformation", NS))
               for e in mapping.findall("ssm:MappingEntry", NS)
               if e.get("source") in lengths]  # fmt: skip
    assert [(s, t) for s, t, _ in entries] == [
        ("target_half_side", "target_half_side"), ("target_half_side", "target.half_size"),
        ("target_half_side", "camera.half_size"), ("target_half_side", "vision.half_size"),
        ("camera_mount_z", "camera_mount_z"), ("camera_mount_z", "camera.cam_z"),
        ("camera_mount_z", "vision.cam_offset"), ("camera_mount_z", "guidance.cam_z"),
    ]  # fmt: skip
    linear = entries[-2][2]
    assert (linear.get("factor"), linear.get("offset")) == ("-1.0", "0.0")
    camera = system.find("ssd:Elements/ssd:Component[@name='camera']", NS)
    kinds = {c.get("name"): c.get("kind") for c in camera.findall("ssd:Connectors/ssd:Connector",
                                                                   NS)}  # fmt: skip
    assert kinds["half_size"] == kinds["cam_z"] == "parameter" and kinds["u1"] == "output"
    # the copies in the components' own sets, for tools without system-level bindings
    own = etree.fromstring(members["resources/vision.ssv"])
    tag = f"{{{NS['ssv']}}}Parameter"
    reals = {p.get("name"): p.find("ssv:Real", NS) for p in own.iter(tag)}
    assert reals["half_size"].get("value") == "0.25" and reals["cam_offset"].get("value") == "0.08"


def test_the_round_trip_keeps_the_system_parameters_and_the_values(exported):
    path, _members, _ssd = exported
    data = read_ssp(path)
    assert data["parameters"]["camera_mount_z"] == {
        "unit": "m", "description": "the camera's z in the body frame (z up; below the centre "
        "of mass < 0)", "value": -0.08,
        "bind": ["camera.cam_z", {"to": "vision.cam_offset", "factor": -1.0, "offset": 0.0},
                 "guidance.cam_z"],
    }  # fmt: skip
    assert "half_size" not in data["components"]["camera"]["parameters"]  # the copy dropped
    original, back = load(PAPER, SET, stop=0.05), load(path)

    def described(system):
        return [(p.name, p.type, p.value, p.unit, p.description,
                 [(b.target.full, b.factor, b.offset) for b in p.bindings])
                for p in system.parameters]  # fmt: skip

    assert described(back) == described(original)
    for a, b in zip(original.components, back.components):
        assert dict(a.values) == dict(b.values), a.name


def _ssd(body: str) -> str:
    return (
        f'<ssd:SystemStructureDescription version="1.0" name="other" xmlns:ssd="{NS["ssd"]}" '
        f'xmlns:ssc="{NS["ssc"]}" xmlns:ssv="{NS["ssv"]}">{body}</ssd:SystemStructureDescription>'
    )


def _other_tool(tmp_path, fmu, values: str, extra_camera: str = "") -> Path:
    """An SSP as a tool that follows SSP's connections writes it: a parameter connector of
    the system, its value in the system's bindings, connections to the components."""
    real = '<ssd:Connector name="{}" kind="parameter"><ssc:Real/></ssd:Connector>'
    body = f"""<ssd:System name="root">
  <ssd:Connectors>{real.format("size")}{real.format("mount")}{real.format("unused")}
  </ssd:Connectors>
  <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
    <ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>{values}</ssv:Parameters>
    </ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
  <ssd:Elements>
    <ssd:Component name="target" source="resources/t.fmu">
      <ssd:Connectors>{real.format("half_size")}</ssd:Connectors></ssd:Component>
    <ssd:Component name="camera" source="resources/c.fmu">
      <ssd:Connectors>{real.format("half_size")}{real.format("cam_z")}</ssd:Connectors>
      {extra_camera}</ssd:Component>
  </ssd:Elements>
  <ssd:Connections>
    <ssd:Connection startConnector="size" endElement="target" endConnector="half_size"/>
    <ssd:Connection startElement="camera" startConnector="half_size" endConnector="size"/>
    <ssd:Connection startConnector="mount" endElement="camera" endConnector="cam_z">
      <ssc:LinearTransformation factor="-1.0" offset="0.0"/></ssd:Connection>
  </ssd:Connections>
</ssd:System>"""
    path = tmp_path / "other.ssp"
    assert schema("SystemStructureDescription.xsd").validate(etree.fromstring(_ssd(body)))
    with zipfile.ZipFile(path, "w") as zf:
        zf.writestr("SystemStructure.ssd", _ssd(body))
        zf.write(fmu("GroundTarget"), "resources/t.fmu")
        zf.write(fmu("Camera"), "resources/c.fmu")
    return path


def _real(name, value):
    return f'<ssv:Parameter name="{name}"><ssv:Real value="{value}"/></ssv:Parameter>'


def test_the_connection_form_of_another_tool_is_read(tmp_path, fmu):
    """Both orientations of a system-to-component connection bind; ``camera.f``, a
    hierarchical name in the system's bindings, sets that component's parameter; a parameter
    connector of the system that binds nothing is left out."""
    values = _real("size", 0.3) + _real("mount", 0.07) + _real("camera.f", 0.005)
    system = load(_other_tool(tmp_path, fmu, values), stop=0.01)
    found = {p.name: p for p in system.parameters}
    assert set(found) == {"size", "mount"}  # the connector that binds nothing is left out
    assert [b.target.full for b in found["size"].bindings] == ["target.half_size",
                                                               "camera.half_size"]  # fmt: skip
    assert dict(system.component("target").values)["half_size"] == 0.3
    camera = dict(system.component("camera").values)
    assert (camera["half_size"], camera["cam_z"], camera["f"]) == (0.3, -0.07, 0.005)


def test_a_component_value_that_contradicts_its_binding_is_an_error(tmp_path, fmu):
    own = ('<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues><ssv:ParameterSet '
           f'version="1.0" name="p"><ssv:Parameters>{_real("half_size", 0.4)}</ssv:Parameters>'
           "</ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding>"
           "</ssd:ParameterBindings>")  # fmt: skip
    path = _other_tool(tmp_path, fmu, _real("size", 0.3) + _real("mount", 0.05), own)
    with pytest.raises(ValidationError) as info:
        load(path, stop=0.01)
    assert info.value.problems == [
        f"{path}: components.camera.parameters.half_size: camera.half_size is set by the "
        "system parameter size (parameters.size.bind.1): set that (--set parameters.size="
        "VALUE), or leave camera.half_size out of its bind"
    ]


def test_a_system_binding_of_an_unknown_name_is_one_line(tmp_path, fmu):
    path = _other_tool(tmp_path, fmu, _real("size", 0.3) + _real("sise", 0.3))
    with pytest.raises(ConfigError) as info:
        load(path)
    message = str(info.value)
    assert "\n" not in message and message == (
        f"{path}: ssd:System/ssd:ParameterBindings: parameter 'sise': expected a parameter "
        "connector of the system or component.variable"
    )
