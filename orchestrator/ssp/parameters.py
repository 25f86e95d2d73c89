"""System parameters in SSP 1.0: export and import (docs/interop.md, "System parameters").

:func:`write_parameters` writes each system parameter of a checked system as

* a connector of the system, ``kind="parameter"``, typed (``ssc:Real unit="m"``, the unit
  defined under ``ssd:Units`` from the FMU that declares it) and described;
* its value in the system's own ``ssd:ParameterBindings``: an inline ``ssv:ParameterSet``,
  with an ``ssm:ParameterMapping`` that maps it onto the connector and onto each bound
  component parameter by its hierarchical name (``camera.half_size``; an
  ``ssc:LinearTransformation`` where the binding has a factor or offset): bindings at the
  system level take precedence over a component's own (SSP 1.0, ``TParameterBindings``);
* a ``kind="parameter"`` connector on each bound component for its parameter.

The bound value is also in each component's own parameter set (the loader put it among the
component's values), for the tools that ignore system-level bindings: libcosim and ecos both
load such an SSP and apply only the components' sets. SSP's other spelling of the same
thing, a connection from the system's parameter connector to each component's, is what
:func:`read_parameters` also reads (an SSP from another tool) but not what the export
writes: libcosim and ecos refuse to load a connection without ``startElement``.

:func:`read_parameters` turns either spelling back into the config's ``parameters:``
section, and drops from the components' values the copies that equal their bound value.
"""

from __future__ import annotations

from .names import NS, PARAMETER_SET, qname, real_text, ssp_type, value_text

SSM = NS["ssm"]
#: The base-unit exponents of ``ssc:BaseUnit`` (and of fmpy's ``BaseUnit``).
EXPONENTS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


# -- export ------------------------------------------------------------------------------------


def write_parameters(root, system_el, elements, system) -> None:
    """Add the system's parameters to the SSD being written (module docstring): call it
    after the components and connections, before the default experiment."""
    from lxml import etree

    if not system.parameters:
        return
    units = _unit_definitions(system)
    connectors = etree.Element(qname("ssd", "Connectors"))
    for parameter in system.parameters:
        c = etree.SubElement(connectors, qname("ssd", "Connector"), name=parameter.name,
                             kind="parameter")  # fmt: skip
        if parameter.description:
            c.set("description", parameter.description)
        typed = etree.SubElement(c, qname("ssc", ssp_type(parameter.type)))
        if parameter.unit in units:
            typed.set("unit", parameter.unit)
    system_el.insert(0, connectors)
    system_el.insert(1, _system_bindings(system.parameters))
    for parameter in system.parameters:
        for binding in parameter.bindings:
            _component_connector(elements, binding.target)
    used = sorted({p.unit for p in system.parameters if p.unit in units})
    if used:
        units_el = etree.Element(qname("ssd", "Units"))
        for name in used:
            unit = etree.SubElement(units_el, qname("ssc", "Unit"), name=name)
            etree.SubElement(unit, qname("ssc", "BaseUnit"), **units[name])
        system_el.addnext(units_el)


def _system_bindings(parameters):
    """``ssd:ParameterBindings`` of the system: the values and their mapping."""
    from lxml import etree

    bindings = etree.Element(qname("ssd", "ParameterBindings"))
    binding = etree.SubElement(bindings, qname("ssd", "ParameterBinding"))
    values = etree.SubElement(binding, qname("ssd", "ParameterValues"))
    pset = etree.SubElement(values, qname("ssv", "ParameterSet"), version="1.0",
                            name=PARAMETER_SET)  # fmt: skip
    listed = etree.SubElement(pset, qname("ssv", "Parameters"))
    for parameter in parameters:
        p = etree.SubElement(listed, qname("ssv", "Parameter"), name=parameter.name)
        etree.SubElement(p, qname("ssv", ssp_type(parameter.type)),
                         value=value_text(parameter.type, parameter.value))  # fmt: skip
    mapping_el = etree.SubElement(binding, qname("ssd", "ParameterMapping"))
    mapping = etree.SubElement(mapping_el, f"{{{SSM}}}ParameterMapping", nsmap={"ssm": SSM},
                               version="1.0")  # fmt: skip
    for parameter in parameters:
        etree.SubElement(mapping, f"{{{SSM}}}MappingEntry", source=parameter.name,
                         target=parameter.name)  # fmt: skip
        for b in parameter.bindings:
            entry = etree.SubElement(mapping, f"{{{SSM}}}MappingEntry", source=parameter.name,
                                     target=b.target.full)  # fmt: skip
            if (b.factor, b.offset) != (1.0, 0.0):
                linear = {"factor": real_text(b.factor), "offset": real_text(b.offset)}
                etree.SubElement(entry, qname("ssc", "LinearTransformation"), **linear)
    return bindings


def _component_connector(elements, target) -> None:
    """A ``kind="parameter"`` connector for ``target`` on its component's element."""
    from lxml import etree

    component = elements.find(f"ssd:Component[@name='{target.component}']", NS)
    connectors = component.find("ssd:Connectors", NS)
    if connectors is None:
        connectors = etree.Element(qname("ssd", "Connectors"))
        component.insert(0, connectors)
    c = etree.SubElement(connectors, qname("ssd", "Connector"), name=target.name,
                         kind="parameter")  # fmt: skip
    etree.SubElement(c, qname("ssc", ssp_type(target.type)))


def _unit_definitions(system) -> dict[str, dict[str, str]]:
    """Unit name -> the ``ssc:BaseUnit`` attributes of its definition in a bound FMU."""
    components = {c.name: c for c in system.components}
    out: dict[str, dict[str, str]] = {}
    for parameter in system.parameters:
        for binding in parameter.bindings:
            described = components[binding.target.component].description
            for unit in getattr(described, "unitDefinitions", None) or ():
                base = unit.baseUnit
                if unit.name != parameter.unit or base is None or unit.name in out:
                    continue
                attributes = {k: str(getattr(base, k)) for k in EXPONENTS if getattr(base, k)}
                for key, plain in (("factor", 1.0), ("offset", 0.0)):
                    if float(getattr(base, key)) != plain:
                        attributes[key] = real_text(getattr(base, key))
                out[unit.name] = attributes
    return out


# -- import ------------------------------------------------------------------------------------


def parameter_connectors(system_el) -> dict[str, dict]:
    """The system's parameter connectors: name -> ``{unit?, description?}``."""
    out = {}
    for c in system_el.findall("ssd:Connectors/ssd:Connector", NS):
        if c.get("kind") != "parameter" or c.get("name") is None:
            continue
        spec: dict = {}
        typed = next((t for t in c if isinstance(t.tag, str) and t.get("unit")), None)
        if typed is not None:
            spec["unit"] = typed.get("unit")
        if c.get("description"):
            spec["description"] = c.get("description")
        out[c.get("name")] = spec
    return out


def mapping_entries(binding, reader, where: str) -> list[tuple[str, str, float, float]]:
    """``(source, target, factor, offset)`` of an inline ``ssm:ParameterMapping`` of one
    ``ssd:ParameterBinding``."""
    out = []
    mapping = binding.find("ssd:ParameterMapping", NS)
    if mapping is None:
        return out
    if mapping.get("source"):
        reader.fail(f"{where}/ssd:ParameterMapping", "a mapping file (source) is not supported: "
                    "expected it inline")  # fmt: skip
    for i, entry in enumerate(mapping.iter(f"{{{SSM}}}MappingEntry")):
        ew = f"{where}/ssm:MappingEntry[{i + 1}]"
        source, target = reader.attr(entry, "source", ew), reader.attr(entry, "target", ew)
        linear = entry.find("ssc:LinearTransformation", NS)
        factor = reader.number(linear, "factor", ew, 1.0) if linear is not None else 1.0
        offset = reader.number(linear, "offset", ew, 0.0) if linear is not None else 0.0
        out.append((source, target, factor, offset))
    return out


def read_parameters(system_el, values: dict, entries: list, components: dict, reader) -> dict:
    """The config's ``parameters:`` from the system's parameter connectors, the values and
    mapping ``entries`` of its own parameter bindings and the connections from a parameter
    connector; the components' copies of the bound values are dropped from ``components``
    (a config dict's, edited in place), and a hierarchical value (``camera.f``) of the
    system's bindings becomes that component's parameter."""
    connectors = parameter_connectors(system_el)
    found: dict[str, dict] = {name: {**spec, "bind": []} for name, spec in connectors.items()}
    mapped = set()
    for source, target, factor, offset in entries:
        if source not in found:
            reader.fail("ssd:System/ssd:ParameterBindings", f"mapping entry {source!r} -> "
                        f"{target!r}: {source!r} is not a parameter connector of the system")
        mapped.add(source)
        if target != source:
            found[source]["bind"].append(_binding(target, factor, offset))
    for i, c in enumerate(system_el.findall("ssd:Connections/ssd:Connection", NS)):
        ends = [(c.get(f"{e}Element"), c.get(f"{e}Connector")) for e in ("start", "end")]
        outer = [connector for element, connector in ends if element is None]
        inner = [(element, connector) for element, connector in ends if element is not None]
        if len(outer) == 1 and len(inner) == 1 and outer[0] in found:
            linear = c.find("ssc:LinearTransformation", NS)
            where = f"ssd:Connection[{i + 1}]"
            factor = reader.number(linear, "factor", where, 1.0) if linear is not None else 1.0
            offset = reader.number(linear, "offset", where, 0.0) if linear is not None else 0.0
            found[outer[0]]["bind"].append(_binding(".".join(inner[0]), factor, offset))
    for name, value in values.items():
        comp, dot, var = name.partition(".")
        if dot and comp in components:
            components[comp].setdefault("parameters", {})[var] = value
        elif name in found:
            found[name]["value"] = value
        else:
            reader.fail("ssd:System/ssd:ParameterBindings", f"parameter {name!r}: expected a "
                        "parameter connector of the system or component.variable")  # fmt: skip
    for spec in found.values():
        _drop_copies(spec, components)
    # a parameter connector of the system that binds nothing sets nothing: left out
    return {name: spec for name, spec in found.items() if spec["bind"]}


def _binding(target: str, factor: float, offset: float):
    if (factor, offset) == (1.0, 0.0):
        return target
    return {"to": target, "factor": factor, "offset": offset}


def parameter_connection(c, parameters: dict) -> bool:
    """Whether the ``ssd:Connection`` ``c`` binds a system parameter (read above)."""
    ends = [(c.get(f"{e}Element"), c.get(f"{e}Connector")) for e in ("start", "end")]
    outer = [connector for element, connector in ends if element is None]
    return len(outer) == 1 and outer[0] in parameters and any(e for e, _ in ends)


def _drop_copies(spec: dict, components: dict) -> None:
    """Remove from the components the values of bound parameters that equal what the
    binding gives (the export's copies for tools without system-level bindings)."""
    if spec.get("value") is None:
        return
    value = spec["value"]
    for entry in spec["bind"]:
        target = entry if isinstance(entry, str) else entry["to"]
        factor, offset = (1.0, 0.0) if isinstance(entry, str) else (entry["factor"],
                                                                     entry["offset"])
        bound = value if (factor, offset) == (1.0, 0.0) else factor * value + offset
        comp, _, var = target.partition(".")
        own = (components.get(comp) or {}).get("parameters") or {}
        if var in own and own[var] == bound:
            del own[var]
            if not own:
                del components[comp]["parameters"]
