"""SSP 1.0 export and import (System Structure and Parameterization, ssp-standard.org).

:func:`export_ssp` writes a checked config as an ``.ssp`` archive that other FMI tools load
(libcosim/libcosimpy, fmpy, OMSimulator, ecos):

``SystemStructure.ssd``
    one ``ssd:Component`` per component (``source="resources/<Model>.fmu"``) with a connector
    (``kind``, ``ssc:Real``/``ssc:Integer``/``ssc:Boolean``) for every input and output of its
    FMU; one ``ssd:Connection`` per connection, with an ``ssc:LinearTransformation`` where the
    config has a factor or offset; ``ssd:DefaultExperiment`` with start and stop time and the
    OSP annotation that libcosim reads for the base step::

        <ssc:Annotation type="com.opensimulationplatform">
          <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="0.001"/></osp:Algorithm>
        </ssc:Annotation>

    A component with ``multiple: N`` carries ``<osp:StepSizeHint value="N * step"/>`` in its
    own OSP annotation (libcosim's decimation factor: the hint divided by the base step in
    integer nanoseconds, rounded down; the value written is checked to give exactly N).
``resources/<Model>.fmu``
    the FMUs (one file per distinct FMU).
``resources/<component>.ssv``
    the component's parameter and start values (including the seed each component gets from
    ``experiment.seed``) as an ``ssv:ParameterSet``, bound by ``ssd:ParameterBinding
    source=...``: the first (and only) parameter set of a component, which tools apply by
    default.

What SSP has no element for (the algorithm, the seed, the initialization settings, ``record``,
``events``, ``mission``) travels in a top-level annotation of type ``org.quadtrack`` as JSON;
other tools ignore it, :func:`read_ssp` restores it.

:func:`read_ssp` reads an ``.ssp`` written by any tool into a config dict that
:func:`orchestrator.config.load` checks like a YAML file (``load("system.ssp")`` dispatches
on the suffix): components with their FMU paths, parameters and start values (split by the
FMU's causality), connections with their linear transformations, the default experiment, and
the multiples from the step size hints. Every problem is a one-line :class:`ConfigError`
naming the file and the element.
"""

from __future__ import annotations

import atexit
import hashlib
import json
import math
import shutil
import tempfile
import zipfile
from pathlib import Path, PurePosixPath

from .errors import ConfigError

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
}
OSP_TYPE = "com.opensimulationplatform"
QUADTRACK_TYPE = "org.quadtrack"
QT = "https://github.com/quadtrack/ssp"  # namespace of the org.quadtrack annotation
FMU_TYPE = "application/x-fmu-sharedlibrary"
_KINDS = {"input": "input", "output": "output"}
_TYPES = ("Real", "Integer", "Boolean")


def _q(prefix: str, tag: str) -> str:
    return f"{{{NS[prefix]}}}{tag}"


def _real(value: float) -> str:
    return repr(float(value))


def _value_text(kind: str, value) -> str:
    if kind == "Real":
        return _real(value)
    if kind == "Integer":
        return str(int(value))
    return "true" if value else "false"


def step_size_hint(multiple: int, step: float) -> float:
    """``multiple * step`` as a double that libcosim turns into exactly ``multiple`` base
    steps (it truncates seconds to integer nanoseconds, then divides, rounding down)."""
    base = int(step * 1e9)
    hint = multiple * step
    while int(hint * 1e9) < multiple * base:
        hint = math.nextafter(hint, math.inf)
    return hint


# -- export -------------------------------------------------------------------------------


def _system(config, overrides=None, **updates):
    from .structure import System

    if isinstance(config, System):
        return config
    from .config import load

    return load(config, overrides, **updates)


def export_ssp(config, path, overrides=None, **updates) -> Path:
    """Write ``config`` (a YAML path, a dict or a loaded System) as an SSP 1.0 archive.

    ``overrides``/``updates`` as for :func:`orchestrator.config.load` (``stop=3.0``).
    Returns the path written."""
    from lxml import etree

    system = _system(config, overrides, **updates)
    path = Path(path)
    if path.suffix != ".ssp":
        raise ConfigError(f"{path}: expected a file name ending in .ssp")
    exp = system.experiment

    # one archive entry per distinct FMU file, named after its model
    fmu_names: dict[Path, str] = {}
    used: set[str] = set()
    for comp in system.components:
        key = Path(comp.fmu).resolve()
        if key in fmu_names:
            continue
        stem = comp.description.modelName or Path(comp.fmu).stem
        name, n = f"{stem}.fmu", 2
        while name in used:
            name, n = f"{stem}_{n}.fmu", n + 1
        used.add(name)
        fmu_names[key] = name

    root = etree.Element(
        _q("ssd", "SystemStructureDescription"),
        nsmap={k: NS[k] for k in ("ssd", "ssc", "ssv", "osp")},
        version="1.0",
        name=Path(system.source).stem if system.source != "<dict>" else "quadtrack",
        generationTool="quadtrack",
    )
    sys_el = etree.SubElement(root, _q("ssd", "System"), name="system")
    elements = etree.SubElement(sys_el, _q("ssd", "Elements"))
    ssv_files: dict[str, bytes] = {}
    for comp in system.components:
        el = etree.SubElement(
            elements,
            _q("ssd", "Component"),
            name=comp.name,
            type=FMU_TYPE,
            source=f"resources/{fmu_names[Path(comp.fmu).resolve()]}",
        )
        ports = [
            v for v in comp.description.modelVariables if v.causality in _KINDS and v.type in _TYPES
        ]
        if ports:
            connectors = etree.SubElement(el, _q("ssd", "Connectors"))
            for v in ports:
                c = etree.SubElement(
                    connectors, _q("ssd", "Connector"), name=v.name, kind=_KINDS[v.causality]
                )
                etree.SubElement(c, _q("ssc", v.type))
        if comp.values:
            ssv_name = f"resources/{comp.name}.ssv"
            ssv_files[ssv_name] = _parameter_set(comp)
            bindings = etree.SubElement(el, _q("ssd", "ParameterBindings"))
            etree.SubElement(bindings, _q("ssd", "ParameterBinding"), source=ssv_name)
        if comp.multiple != 1:
            ann = etree.SubElement(el, _q("ssd", "Annotations"))
            a = etree.SubElement(ann, _q("ssc", "Annotation"), type=OSP_TYPE)
            etree.SubElement(
                a,
                _q("osp", "StepSizeHint"),
                value=_real(step_size_hint(comp.multiple, exp.step)),
            )
    if system.connections:
        conns = etree.SubElement(sys_el, _q("ssd", "Connections"))
        for conn in system.connections:
            c = etree.SubElement(
                conns,
                _q("ssd", "Connection"),
                startElement=conn.source.component,
                startConnector=conn.source.name,
                endElement=conn.target.component,
                endConnector=conn.target.name,
            )
            if (conn.factor, conn.offset) != (1.0, 0.0):
                etree.SubElement(
                    c,
                    _q("ssc", "LinearTransformation"),
                    factor=_real(conn.factor),
                    offset=_real(conn.offset),
                )
    default = etree.SubElement(
        root, _q("ssd", "DefaultExperiment"), startTime=_real(exp.start), stopTime=_real(exp.stop)
    )
    ann = etree.SubElement(default, _q("ssd", "Annotations"))
    a = etree.SubElement(ann, _q("ssc", "Annotation"), type=OSP_TYPE)
    alg = etree.SubElement(a, _q("osp", "Algorithm"))
    etree.SubElement(alg, _q("osp", "FixedStepAlgorithm"), baseStepSize=_real(exp.step))

    extras = {
        "experiment": {
            "seed": exp.seed,
            "algorithm": exp.algorithm,
            "init_iterations": exp.init_iterations,
            "init_tolerance": exp.init_tolerance,
        }
    }
    for key in ("record", "events", "mission"):
        if system.resolved.get(key) is not None:
            extras[key] = system.resolved[key]
    top = etree.SubElement(root, _q("ssd", "Annotations"))
    a = etree.SubElement(top, _q("ssc", "Annotation"), type=QUADTRACK_TYPE)
    config_el = etree.SubElement(a, f"{{{QT}}}Config", nsmap={"qt": QT})
    config_el.text = json.dumps(extras, sort_keys=True, default=str)

    ssd = etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".ssp.part")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("SystemStructure.ssd", ssd)
        for name, data in ssv_files.items():
            zf.writestr(name, data)
        for fmu, name in fmu_names.items():
            zf.write(fmu, f"resources/{name}", compress_type=zipfile.ZIP_STORED)
    tmp.replace(path)
    return path


def _parameter_set(comp) -> bytes:
    from lxml import etree

    root = etree.Element(
        _q("ssv", "ParameterSet"),
        nsmap={"ssv": NS["ssv"], "ssc": NS["ssc"]},
        version="1.0",
        name=f"{comp.name}_values",
    )
    params = etree.SubElement(root, _q("ssv", "Parameters"))
    for name, value in comp.values:
        kind = comp.variables[name].type
        p = etree.SubElement(params, _q("ssv", "Parameter"), name=name)
        etree.SubElement(p, _q("ssv", kind), value=_value_text(kind, value))
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)


# -- import -------------------------------------------------------------------------------

_extracted: dict[str, Path] = {}
_root: Path | None = None


def _cleanup() -> None:
    if _root is not None:
        shutil.rmtree(_root, ignore_errors=True)


def _extract(path: Path) -> Path:
    """Extract ``path`` once per process and content (FMUs inside must keep one folder)."""
    global _root
    from .safezip import safe_extract

    try:
        digest = hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError as error:
        raise ConfigError(f"{path}: cannot read: {error.strerror or error}") from None
    if digest in _extracted:
        return _extracted[digest]
    if _root is None:
        _root = Path(tempfile.mkdtemp(prefix="quadtrack_ssp_"))
        atexit.register(_cleanup)
    folder = safe_extract(path, _root / digest[:16])
    _extracted[digest] = folder
    return folder


class _Reader:
    def __init__(self, path: Path):
        self.path = path

    def fail(self, where: str, message: str):
        raise ConfigError(f"{self.path}: {where}: {message}")

    def attr(self, el, name: str, where: str, default=None, required=True):
        value = el.get(name)
        if value is None:
            if required and default is None:
                self.fail(where, f"missing attribute {name}")
            return default
        return value

    def number(self, el, name: str, where: str, default=None):
        text = self.attr(el, name, where, default=default)
        if text is default:
            return default
        try:
            value = float(text)
        except ValueError:
            self.fail(where, f"attribute {name}: expected a number, got {text!r}")
        if not math.isfinite(value):
            self.fail(where, f"attribute {name}: expected a finite number, got {text!r}")
        return value


def _parse_value(reader: _Reader, el, where: str):
    for kind in _TYPES + ("String", "Enumeration", "Binary"):
        typed = el.find(f"ssv:{kind}", NS)
        if typed is None:
            continue
        if kind not in _TYPES:
            reader.fail(where, f"{kind} values are not supported (Real, Integer, Boolean)")
        text = reader.attr(typed, "value", f"{where}/ssv:{kind}")
        try:
            if kind == "Real":
                return float(text)
            if kind == "Integer":
                return int(text)
        except ValueError:
            reader.fail(f"{where}/ssv:{kind}", f"expected an {kind}, got {text!r}")
        if text in ("true", "1"):
            return True
        if text in ("false", "0"):
            return False
        reader.fail(f"{where}/ssv:{kind}", f"expected true or false, got {text!r}")
    reader.fail(where, "expected an ssv:Real, ssv:Integer or ssv:Boolean value")


def _parameter_values(reader: _Reader, pset, where: str) -> dict:
    if pset.tag != _q("ssv", "ParameterSet"):
        reader.fail(where, f"expected an ssv:ParameterSet, got {pset.tag}")
    values = {}
    for i, p in enumerate(pset.findall("ssv:Parameters/ssv:Parameter", NS)):
        pw = f"{where}/ssv:Parameter[{i + 1}]"
        name = reader.attr(p, "name", pw)
        values[name] = _parse_value(reader, p, f"{pw} ({name})")
    return values


def _inside(folder: Path, source: str, reader: _Reader, where: str) -> Path:
    text = source[len("file:") :] if source.startswith("file:") and "//" not in source else source
    rel = PurePosixPath(text.replace("\\", "/"))
    if "://" in source or rel.is_absolute() or ".." in rel.parts:
        reader.fail(where, f"source {source!r}: expected a path inside the archive")
    target = folder / rel
    if not target.is_file():
        reader.fail(where, f"source {source!r}: no such file in the archive")
    return target


def read_ssp(path) -> dict:
    """A config dict (the YAML schema of docs/config.md) from an SSP 1.0 archive."""
    from fmpy import read_model_description
    from lxml import etree

    path = Path(path)
    reader = _Reader(path)
    if not path.is_file():
        raise ConfigError(f"{path}: no such SSP file")
    folder = _extract(path)
    ssd_path = folder / "SystemStructure.ssd"
    if not ssd_path.is_file():
        reader.fail("SystemStructure.ssd", "missing (expected at the root of the archive)")
    try:
        root = etree.parse(str(ssd_path)).getroot()
    except etree.XMLSyntaxError as error:
        reader.fail("SystemStructure.ssd", f"XML syntax error: {error}")
    if root.tag != _q("ssd", "SystemStructureDescription"):
        reader.fail("SystemStructure.ssd", f"expected ssd:SystemStructureDescription (SSP 1.0), "
                    f"got {root.tag}")  # fmt: skip
    system = root.find("ssd:System", NS)
    if system is None:
        reader.fail("ssd:SystemStructureDescription", "missing ssd:System")

    experiment: dict = {}
    default = root.find("ssd:DefaultExperiment", NS)
    if default is not None:
        where = "ssd:DefaultExperiment"
        start = reader.number(default, "startTime", where, default=0.0)
        stop = (
            reader.number(default, "stopTime", where, default=None)
            if default.get("stopTime") is not None
            else None
        )
        experiment["start"] = start
        if stop is not None:
            experiment["stop"] = stop
        for a in default.findall("ssd:Annotations/ssc:Annotation", NS):
            if a.get("type") != OSP_TYPE:
                continue
            fixed = a.find("osp:Algorithm/osp:FixedStepAlgorithm", NS)
            if fixed is None:
                reader.fail(f"{where}/ssc:Annotation", "expected osp:Algorithm/"
                            "osp:FixedStepAlgorithm")  # fmt: skip
            experiment["step"] = reader.number(
                fixed, "baseStepSize", f"{where}/osp:FixedStepAlgorithm"
            )
    step = experiment.get("step", 1e-3)

    extras: dict = {}
    for a in root.findall("ssd:Annotations/ssc:Annotation", NS):
        if a.get("type") == QUADTRACK_TYPE and len(a):
            try:
                extras = json.loads(a[0].text or "{}")
            except json.JSONDecodeError as error:
                reader.fail("ssd:Annotations/org.quadtrack", f"invalid JSON: {error}")
            if not isinstance(extras, dict):
                reader.fail("ssd:Annotations/org.quadtrack", "expected a JSON object")

    components: dict = {}
    elements = system.find("ssd:Elements", NS)
    for el in elements if elements is not None else ():
        if not isinstance(el.tag, str):
            continue  # comments
        tag = etree.QName(el).localname
        if tag == "System":
            reader.fail(f"ssd:System {el.get('name')!r}", "nested systems are not supported")
        if tag != "Component":
            reader.fail(f"ssd:Elements/{tag}", "only ssd:Component elements are supported")
        name = reader.attr(el, "name", "ssd:Component")
        where = f"ssd:Component {name!r}"
        if name in components:
            reader.fail(where, "a second component of this name")
        kind = el.get("type", FMU_TYPE)
        if kind != FMU_TYPE:
            reader.fail(where, f"type {kind!r}: expected {FMU_TYPE} (an FMU)")
        fmu = _inside(folder, reader.attr(el, "source", where), reader, where)
        try:
            description = read_model_description(str(fmu), validate=False)
        except Exception as error:
            reader.fail(where, f"{fmu.name}: not a readable FMU ({error})")
        causality = {v.name: v.causality for v in description.modelVariables}
        spec: dict = {"fmu": str(fmu)}
        values: dict = {}
        for i, binding in enumerate(el.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS)):
            bw = f"{where}/ssd:ParameterBinding[{i + 1}]"
            if binding.get("prefix"):
                reader.fail(bw, "prefix is not supported (bind each component's own values)")
            source = binding.get("source")
            if source is not None:
                ssv = _inside(ssd_path.parent, source, reader, bw)
                try:
                    pset = etree.parse(str(ssv)).getroot()
                except etree.XMLSyntaxError as error:
                    reader.fail(f"{bw} {source}", f"XML syntax error: {error}")
                values.update(_parameter_values(reader, pset, f"{source}"))
            for pset in binding.findall("ssd:ParameterValues/ssv:ParameterSet", NS):
                values.update(_parameter_values(reader, pset, f"{bw}/ssv:ParameterSet"))
            if binding.find("ssd:ParameterMapping", NS) is not None:
                reader.fail(bw, "ssd:ParameterMapping is not supported")
        params = {k: v for k, v in values.items() if causality.get(k, "parameter") == "parameter"}
        starts = {k: v for k, v in values.items() if k not in params}
        if params:
            spec["parameters"] = params
        if starts:
            spec["start"] = starts
        for a in el.findall("ssd:Annotations/ssc:Annotation", NS):
            hint = a.find("osp:StepSizeHint", NS) if a.get("type") == OSP_TYPE else None
            if hint is None:
                continue
            value = reader.number(hint, "value", f"{where}/osp:StepSizeHint")
            multiple = int(value * 1e9 + 0.5) / int(step * 1e9 + 0.5)
            if value <= 0 or abs(multiple - round(multiple)) > 1e-9:
                reader.fail(
                    f"{where}/osp:StepSizeHint",
                    f"value {value:g}: expected a whole multiple of the base step ({step:g} s)",
                )
            if round(multiple) != 1:
                spec["multiple"] = int(round(multiple))
        components[name] = spec

    connections = []
    for i, c in enumerate(system.findall("ssd:Connections/ssd:Connection", NS)):
        where = f"ssd:Connection[{i + 1}]"
        ends = []
        for end in ("start", "end"):
            element = c.get(f"{end}Element")
            connector = reader.attr(c, f"{end}Connector", where)
            if element is None:
                reader.fail(where, f"{end}Connector {connector!r} of the system itself: "
                            "system connectors are not supported")  # fmt: skip
            if element not in components:
                reader.fail(where, f"{end}Element {element!r} is not a component of the system")
            ends.append(f"{element}.{connector}")
        entry: dict = {"from": ends[0], "to": ends[1]}
        linear = c.find("ssc:LinearTransformation", NS)
        if linear is None:
            linear = c.find("ssd:LinearTransformation", NS)  # fmpy's (non-standard) spelling
        if linear is not None:
            entry["factor"] = reader.number(linear, "factor", f"{where}/LinearTransformation", 1.0)
            entry["offset"] = reader.number(linear, "offset", f"{where}/LinearTransformation", 0.0)
        for other in ("BooleanMappingTransformation", "IntegerMappingTransformation",
                      "EnumerationMappingTransformation"):  # fmt: skip
            if c.find(f"ssc:{other}", NS) is not None:
                reader.fail(where, f"ssc:{other} is not supported")
        connections.append(entry)

    config: dict = {"experiment": {**(extras.get("experiment") or {}), **experiment}}
    config["components"] = components
    config["connections"] = connections
    for key in ("record", "events", "mission"):
        if extras.get(key) is not None:
            config[key] = extras[key]
    return config
