"""SSP 1.0 export: a checked system as an ``.ssp`` archive.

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
    the FMUs (one file per distinct FMU; names reduced to letters, digits, ``._-``).
``resources/<component>.ssv``
    the component's parameter and start values (including the seed each component gets from
    ``experiment.seed``) as an ``ssv:ParameterSet``, bound by ``ssd:ParameterBinding
    source=...``. Every set has the one name :data:`orchestrator.ssp.names.PARAMETER_SET`
    (``initialValues``): libcosim and this master apply every bound set; ecos applies the sets
    of the name it is given (``--parameterSet initialValues``).
System parameters
    a parameter connector of the system each, their values and mapping onto the components'
    parameters in the system's own parameter bindings (:mod:`orchestrator.ssp.parameters`).

What SSP has no element for (the algorithm, the seed, the initialization settings, ``record``,
``events``, and a caller's own sections such as ``mission``) travels in a top-level
annotation of type ``org.fmi-orchestrator.config`` as JSON; other tools ignore it,
:func:`orchestrator.ssp.reader.read_ssp` restores it.
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

from ..errors import ConfigError
from ..fmi.types import INT_MAX, INT_MIN, TYPES
from ..structure import System
from .names import (
    CONFIG_NS,
    CONFIG_TYPE,
    FMU_TYPE,
    NS,
    OSP_TYPE,
    PARAMETER_SET,
    entry_name,
    qname,
    real_text,
    ssp_type,
    step_size_hint,
    value_text,
)
from .parameters import write_parameters

_KINDS = ("input", "output")
#: Config sections that SSP has elements for; every other top-level key travels in the
#: config annotation (names.CONFIG_TYPE).
_IN_SSP = ("extends", "include", "experiment", "parameters", "components", "connections")


def export_ssp(system: System, path, generation_tool: str = "fmi-orchestrator") -> Path:
    """Write the loaded ``system`` as an SSP 1.0 archive at ``path`` (``.ssp``), naming
    ``generation_tool`` as its author; returns it."""
    from lxml import etree

    path = Path(path)
    if path.suffix != ".ssp":
        raise ConfigError(f"{path}: expected a file name ending in .ssp")
    fmu_names = _fmu_entries(system)
    root = etree.Element(
        qname("ssd", "SystemStructureDescription"),
        nsmap={k: NS[k] for k in ("ssd", "ssc", "ssv", "osp")},
        version="1.0",
        name=Path(system.source).stem if system.source != "<dict>" else "system",
        generationTool=generation_tool,
    )
    sys_el = etree.SubElement(root, qname("ssd", "System"), name="system")
    elements = etree.SubElement(sys_el, qname("ssd", "Elements"))
    ssv_files: dict[str, bytes] = {}
    for comp in system.components:
        source = f"resources/{fmu_names[Path(comp.fmu).resolve()]}"
        ssv_files.update(
            _component_element(elements, comp, source, system.experiment.step, ssv_files)
        )
    if system.connections:
        _connections_element(sys_el, system.connections)
    write_parameters(root, sys_el, elements, system)
    _enumerations_element(sys_el, system)  # right after the system, before the units
    _default_experiment(root, system.experiment)
    _extras_annotation(root, system)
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


def _fmu_entries(system) -> dict[Path, str]:
    """One archive entry per distinct FMU file, named after its model."""
    fmu_names: dict[Path, str] = {}
    used: set[str] = set()
    for comp in system.components:
        key = Path(comp.fmu).resolve()
        if key in fmu_names:
            continue
        stem = entry_name(comp.description.modelName or Path(comp.fmu).stem)
        name, n = f"{stem}.fmu", 2
        while name in used:
            name, n = f"{stem}_{n}.fmu", n + 1
        used.add(name)
        fmu_names[key] = name
    return fmu_names


def _component_element(elements, comp, source: str, step: float, taken) -> dict[str, bytes]:
    """The ``ssd:Component`` of ``comp``; returns its parameter file (name -> bytes), named
    apart from the files ``taken`` already."""
    from lxml import etree

    el = etree.SubElement(
        elements, qname("ssd", "Component"), name=comp.name, type=FMU_TYPE, source=source
    )
    ports = [
        v
        for v in comp.description.modelVariables
        if v.causality in _KINDS and v.type in TYPES and TYPES[v.type].supported
    ]
    if ports:
        connectors = etree.SubElement(el, qname("ssd", "Connectors"))
        for v in ports:
            c = etree.SubElement(
                connectors, qname("ssd", "Connector"), name=v.name, kind=v.causality
            )
            typed = etree.SubElement(c, qname("ssc", ssp_type(v.type)))
            if ssp_type(v.type) == "Enumeration":  # SSP 1.0 names its enumeration type
                typed.set("name", _enumeration_name(v))
    files = {}
    if comp.values:
        ssv_name = f"resources/{entry_name(comp.name)}.ssv"
        n = 2
        while ssv_name in taken:
            ssv_name, n = f"resources/{entry_name(comp.name)}_{n}.ssv", n + 1
        files[ssv_name] = _parameter_set(comp)
        bindings = etree.SubElement(el, qname("ssd", "ParameterBindings"))
        etree.SubElement(bindings, qname("ssd", "ParameterBinding"), source=ssv_name)
    if comp.multiple != 1:
        ann = etree.SubElement(el, qname("ssd", "Annotations"))
        a = etree.SubElement(ann, qname("ssc", "Annotation"), type=OSP_TYPE)
        hint = real_text(step_size_hint(comp.multiple, step))
        etree.SubElement(a, qname("osp", "StepSizeHint"), value=hint)
    return files


def _enumeration_name(variable) -> str:
    """The name of an Enumeration variable's type (its declared type's, else its own)."""
    declared = getattr(variable.declaredType, "name", None)
    return declared or f"{variable.name}_type"


def _enumerations_element(sys_el, system) -> None:
    """``ssd:Enumerations``: the item names and values of every Enumeration connector's type
    (SSP 1.0: an ``ssc:Enumeration`` connector names one of them)."""
    from lxml import etree

    types: dict[str, tuple] = {}
    for comp in system.components:
        for v in comp.description.modelVariables:
            if v.causality in _KINDS and v.type == "Enumeration":
                items = getattr(v.declaredType, "items", None) or ()
                types.setdefault(_enumeration_name(v), tuple((i.name, int(i.value)) for i in items))
    if not types:
        return
    enumerations = etree.Element(qname("ssd", "Enumerations"))
    sys_el.addnext(enumerations)
    for name, items in types.items():
        enumeration = etree.SubElement(enumerations, qname("ssc", "Enumeration"), name=name)
        for item, value in items:
            etree.SubElement(enumeration, qname("ssc", "Item"), name=item, value=str(value))


def _connections_element(sys_el, connections) -> None:
    from lxml import etree

    conns = etree.SubElement(sys_el, qname("ssd", "Connections"))
    for conn in connections:
        c = etree.SubElement(
            conns,
            qname("ssd", "Connection"),
            startElement=conn.source.component,
            startConnector=conn.source.name,
            endElement=conn.target.component,
            endConnector=conn.target.name,
        )
        if (conn.factor, conn.offset) != (1.0, 0.0):
            etree.SubElement(
                c,
                qname("ssc", "LinearTransformation"),
                factor=real_text(conn.factor),
                offset=real_text(conn.offset),
            )


def _default_experiment(root, exp) -> None:
    """start and stop time, and the base step as libcosim's OSP annotation."""
    from lxml import etree

    default = etree.SubElement(
        root,
        qname("ssd", "DefaultExperiment"),
        startTime=real_text(exp.start),
        stopTime=real_text(exp.stop),
    )
    ann = etree.SubElement(default, qname("ssd", "Annotations"))
    a = etree.SubElement(ann, qname("ssc", "Annotation"), type=OSP_TYPE)
    alg = etree.SubElement(a, qname("osp", "Algorithm"))
    etree.SubElement(alg, qname("osp", "FixedStepAlgorithm"), baseStepSize=real_text(exp.step))


def _extras_annotation(root, system) -> None:
    """What SSP has no element for, as JSON in the config annotation."""
    from lxml import etree

    exp = system.experiment
    extras = {
        "experiment": {
            "seed": exp.seed,
            "algorithm": exp.algorithm,
            "init_iterations": exp.init_iterations,
            "init_tolerance": exp.init_tolerance,
        }
    }
    for key, value in system.resolved.items():
        if key not in _IN_SSP and value is not None:
            extras[key] = value
    top = etree.SubElement(root, qname("ssd", "Annotations"))
    a = etree.SubElement(top, qname("ssc", "Annotation"), type=CONFIG_TYPE)
    config_el = etree.SubElement(a, f"{{{CONFIG_NS}}}Config", nsmap={"oc": CONFIG_NS})
    config_el.text = json.dumps(extras, sort_keys=True, default=str)


def _parameter_set(comp) -> bytes:
    from lxml import etree

    root = etree.Element(
        qname("ssv", "ParameterSet"),
        nsmap={"ssv": NS["ssv"], "ssc": NS["ssc"]},
        version="1.0",
        name=PARAMETER_SET,
    )
    params = etree.SubElement(root, qname("ssv", "Parameters"))
    for name, value in comp.values:
        var = comp.variables[name]
        kind, family = var.type, ssp_type(var.type)
        if family == "Integer" and not INT_MIN <= value <= INT_MAX:  # ssv:Integer is an xs:int
            raise ConfigError(f"components.{comp.name}.{name}: {value} does not fit an SSP 1.0 "
                              f"integer (32 bits, [{INT_MIN}, {INT_MAX}]): not exportable")
        if family == "Enumeration":  # its item's name (SSV 1.0), read back through the items
            text = next((item for item, number in var.items if number == value), None)
            if text is None:
                raise ConfigError(f"components.{comp.name}.{name}: {value} is no item of the "
                                  "Enumeration: not exportable")  # fmt: skip
        else:
            text = value_text(kind, value)
        p = etree.SubElement(params, qname("ssv", "Parameter"), name=name)
        etree.SubElement(p, qname("ssv", family), value=text)
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)
