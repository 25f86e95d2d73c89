"""SSP 1.0 import.

:func:`read_ssp` reads an ``.ssp`` written by any tool into a config dict that
:func:`orchestrator.config.load` checks like a YAML file (``load("system.ssp")`` dispatches
on the suffix): components with their FMU paths, parameters and start values (split by the
FMU's causality), connections with their linear transformations, the default experiment, and
the multiples from the step size hints, the system parameters (:mod:`.parameters`). Every
problem is a one-line :class:`ConfigError` naming the file and the element.
"""

from __future__ import annotations

import json
import math
from pathlib import Path, PurePosixPath

from ..errors import ConfigError, FmuError
from ..fmi.archive import extracted
from ..problems import Problems
from .names import CONFIG_TYPE, FMU_TYPE, NS, OSP_TYPE, qname
from .parameters import mapping_entries, parameter_connection, read_parameters

_TYPES = ("Real", "Integer", "Boolean", "String")  # the SSP value types read (any FMI version)

#: The longest step size hint read [s] (a component that steps once a day is a mistake).
MAX_HINT = 86400.0


class _Reader(Problems):
    """Reads stop at the first problem of an SSP (its structure is wrong from there on)."""

    def __init__(self, path: Path):
        super().__init__(str(path))
        self.path = path

    def fail(self, where: str, message: str):
        self.add(where, message)
        raise ConfigError(self.problems[0])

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
    for kind in _TYPES + ("Enumeration", "Binary"):
        typed = el.find(f"ssv:{kind}", NS)
        if typed is None:
            continue
        if kind == "Binary":
            reader.fail(where, f"{kind} values are not supported ({', '.join(_TYPES)})")
        text = reader.attr(typed, "value", f"{where}/ssv:{kind}")
        if kind in ("String", "Enumeration"):  # an Enumeration's item name, checked at load
            return text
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
    reader.fail(where, "expected an ssv:Real, ssv:Integer, ssv:Boolean or ssv:String value")


def _parameter_values(reader: _Reader, pset, where: str) -> dict:
    if pset.tag != qname("ssv", "ParameterSet"):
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
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: no such SSP file")
    reader = _Reader(path)
    try:
        folder = extracted(path)
    except FmuError as error:
        raise ConfigError(str(error)) from None
    root, system = _structure(folder / "SystemStructure.ssd", reader)
    experiment = _experiment(root, reader)
    extras = _extras(root, reader)
    step = experiment.get("step", 1e-3)
    components: dict = {}
    elements = system.find("ssd:Elements", NS)
    for el in elements if elements is not None else ():
        if isinstance(el.tag, str):  # not a comment
            name, spec = _component(el, folder, step, reader)
            if name in components:
                reader.fail(f"ssd:Component {name!r}", "a second component of this name")
            components[name] = spec
    entries: list = []  # the system's parameter mapping
    values = _bound_values(system, folder, "ssd:System", reader, entries)
    parameters = read_parameters(system, values, entries, components, reader)
    connections = [
        _connection(c, i, components, reader)
        for i, c in enumerate(system.findall("ssd:Connections/ssd:Connection", NS))
        if not parameter_connection(c, parameters)
    ]
    config: dict = {"experiment": {**(extras.pop("experiment", None) or {}), **experiment}}
    if parameters:
        config["parameters"] = parameters
    config["components"] = components
    config["connections"] = connections
    config.update({k: v for k, v in extras.items() if v is not None})  # record, events, ...
    return config


def _structure(ssd_path: Path, reader: _Reader):
    """The root element of ``SystemStructure.ssd`` and its ``ssd:System``."""
    from lxml import etree

    if not ssd_path.is_file():
        reader.fail("SystemStructure.ssd", "missing (expected at the root of the archive)")
    try:
        root = etree.parse(str(ssd_path)).getroot()
    except etree.XMLSyntaxError as error:
        reader.fail("SystemStructure.ssd", f"XML syntax error: {error}")
    if root.tag != qname("ssd", "SystemStructureDescription"):
        reader.fail("SystemStructure.ssd", f"expected ssd:SystemStructureDescription (SSP 1.0), "
                    f"got {root.tag}")  # fmt: skip
    system = root.find("ssd:System", NS)
    if system is None:
        reader.fail("ssd:SystemStructureDescription", "missing ssd:System")
    return root, system


def _experiment(root, reader: _Reader) -> dict:
    """start, stop and the base step (libcosim's OSP annotation) of the default experiment."""
    experiment: dict = {}
    default = root.find("ssd:DefaultExperiment", NS)
    if default is None:
        return experiment
    where = "ssd:DefaultExperiment"
    experiment["start"] = reader.number(default, "startTime", where, default=0.0)
    if default.get("stopTime") is not None:
        experiment["stop"] = reader.number(default, "stopTime", where, default=None)
    for a in default.findall("ssd:Annotations/ssc:Annotation", NS):
        if a.get("type") != OSP_TYPE:
            continue
        fixed = a.find("osp:Algorithm/osp:FixedStepAlgorithm", NS)
        if fixed is None:
            reader.fail(f"{where}/ssc:Annotation", "expected osp:Algorithm/"
                        "osp:FixedStepAlgorithm")  # fmt: skip
        experiment["step"] = reader.number(fixed, "baseStepSize", f"{where}/osp:FixedStepAlgorithm")
    return experiment


def _extras(root, reader: _Reader) -> dict:
    """What the config annotation carries (config keys SSP has no element for)."""
    extras: dict = {}
    for a in root.findall("ssd:Annotations/ssc:Annotation", NS):
        if a.get("type") == CONFIG_TYPE and len(a):
            try:
                extras = json.loads(a[0].text or "{}")
            except json.JSONDecodeError as error:
                reader.fail(f"ssd:Annotations/{CONFIG_TYPE}", f"invalid JSON: {error}")
            if not isinstance(extras, dict):
                reader.fail(f"ssd:Annotations/{CONFIG_TYPE}", "expected a JSON object")
    return extras


def _component(el, folder: Path, step: float, reader: _Reader):
    """``(name, spec)``: one ``ssd:Component`` as a config component."""
    from fmpy import read_model_description
    from lxml import etree

    tag = etree.QName(el).localname
    if tag == "System":
        reader.fail(f"ssd:System {el.get('name')!r}", "nested systems are not supported")
    if tag != "Component":
        reader.fail(f"ssd:Elements/{tag}", "only ssd:Component elements are supported")
    name = reader.attr(el, "name", "ssd:Component")
    where = f"ssd:Component {name!r}"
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
    values = _bound_values(el, folder, where, reader)
    params = {k: v for k, v in values.items() if causality.get(k, "parameter") == "parameter"}
    starts = {k: v for k, v in values.items() if k not in params}
    if params:
        spec["parameters"] = params
    if starts:
        spec["start"] = starts
    multiple = _multiple(el, where, step, reader)
    if multiple != 1:
        spec["multiple"] = multiple
    return name, spec


def _bound_values(el, folder: Path, where: str, reader: _Reader, entries=None) -> dict:
    """The values of an element's parameter bindings (files and inline sets), in order; the
    entries of their parameter mappings go into ``entries`` (the system's; a component's
    mapping is not supported)."""
    from lxml import etree

    values: dict = {}
    for i, binding in enumerate(el.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS)):
        bw = f"{where}/ssd:ParameterBinding[{i + 1}]"
        if binding.get("prefix"):
            reader.fail(bw, "prefix is not supported (bind each component's own values)")
        source = binding.get("source")
        if source is not None:
            ssv = _inside(folder, source, reader, bw)
            try:
                pset = etree.parse(str(ssv)).getroot()
            except etree.XMLSyntaxError as error:
                reader.fail(f"{bw} {source}", f"XML syntax error: {error}")
            values.update(_parameter_values(reader, pset, f"{source}"))
        for pset in binding.findall("ssd:ParameterValues/ssv:ParameterSet", NS):
            values.update(_parameter_values(reader, pset, f"{bw}/ssv:ParameterSet"))
        if entries is not None:
            entries.extend(mapping_entries(binding, reader, bw))
        elif binding.find("ssd:ParameterMapping", NS) is not None:
            reader.fail(bw, "ssd:ParameterMapping is not supported")
    return values


def _multiple(el, where: str, step: float, reader: _Reader) -> int:
    """The component's step multiple from its OSP step size hint (1 without one)."""
    multiple = 1
    for a in el.findall("ssd:Annotations/ssc:Annotation", NS):
        hint = a.find("osp:StepSizeHint", NS) if a.get("type") == OSP_TYPE else None
        if hint is None:
            continue
        value = reader.number(hint, "value", f"{where}/osp:StepSizeHint")
        if not step <= value <= MAX_HINT or int(step * 1e9 + 0.5) < 1:
            reader.fail(
                f"{where}/osp:StepSizeHint",
                f"value {value:g}: expected a step of at least the base step ({step:g} s) and at "
                f"most {MAX_HINT:g} s",
            )
        ratio = int(value * 1e9 + 0.5) / int(step * 1e9 + 0.5)
        if abs(ratio - round(ratio)) > 1e-9:
            reader.fail(
                f"{where}/osp:StepSizeHint",
                f"value {value:g}: expected a whole multiple of the base step ({step:g} s)",
            )
        multiple = int(round(ratio))
    return multiple


def _connection(c, i: int, components: dict, reader: _Reader) -> dict:
    """One ``ssd:Connection`` as a config connection entry."""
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
    return entry
