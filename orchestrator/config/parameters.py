"""System parameters: a value set once per system and bound to the components' own
parameters. SSP 1.0 is the model (a parameter connector of the system, the system's
parameter bindings, and from that connector to a parameter of each component):

    parameters:
      target_half_side:                        # letters, digits and _ (not a digit first)
        value: 0.2                             # optional: see below
        unit: m                                # optional: the first bound parameter's
        description: half side of the square target          # optional
        bind: [target.half_size, camera.half_size, vision.half_size]
      camera_mount_z:
        bind: [camera.cam_z, {to: vision.cam_offset, factor: -1.0}]

An entry of ``bind`` is ``comp.var`` or ``{to: comp.var, factor, offset}``: the loader sets
that parameter to ``factor value + offset`` (factor and offset on Reals only; a parameter in
another unit needs the factor/offset that converts, as a connection does). Without ``value``
the system parameter takes the bound parameters' own default: the start value in each FMU's
model description, brought back through its binding (``(start - offset) / factor``), which
must be the same for all of them (to 1e-12 relative), so that the default stays stated once,
in the models. A scalar where the mapping is expected is its value: ``parameters:
{target_half_side: 0.25}`` in a config that extends one that binds it, ``--set
parameters.target_half_side=0.25`` (:func:`override_path`).

A bound parameter is set by its system parameter only: setting it also under its component's
``parameters`` or ``start``, or by ``--set comp.var``, is an error (one of the two values would
be lost without a word), and so is a parameter bound twice. To give one component another
value, leave it out of ``bind``.
"""

from __future__ import annotations

import dataclasses
import math
import re

from ..errors import ValidationError
from ..fmi.types import TYPES, convert, start_value, value_of
from ..problems import Problems, close
from ..structure import Binding, SystemParameter, Variable
from .wiring import lookup

KEYS = ("value", "unit", "description", "bind")
BINDING_KEYS = ("to", "factor", "offset")
#: A system parameter's name: an identifier (``--set parameters.NAME=...`` and SSP's
#: hierarchical names ``comp.var`` stay unambiguous).
NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
#: Relative difference below which the bound parameters' defaults count as one value.
AGREE = 1e-12


def normalize(data: dict) -> dict:
    """``data`` with each scalar under ``parameters`` made ``{value: scalar}`` (in place)."""
    raw = data.get("parameters") if isinstance(data, dict) else None
    if isinstance(raw, dict):
        for name, spec in raw.items():
            if not isinstance(spec, dict):
                raw[name] = {"value": spec}
    return data


def override_path(key: str, data: dict) -> list[str]:
    """The key path that ``--set parameters.NAME[.KEY]=...`` sets: ``NAME``'s ``KEY``, its
    ``value`` when only the name is given; an unknown name is an error."""
    _, _, rest = key.partition(".")
    name, dot, tail = rest.partition(".")
    known = data.get("parameters") if isinstance(data.get("parameters"), dict) else {}
    if name not in known:
        raise ValidationError(
            [f"--set: {key}: unknown system parameter {name!r}{close(name, known)} (a config "
             "declares its system parameters under parameters:)"]
        )  # fmt: skip
    return ["parameters", name, *(tail.split(".") if dot else ["value"])]


def check_parameters(data: dict, comps: dict, check: Problems):
    """``(parameters, comps)``: the checked :class:`SystemParameter` of ``data["parameters"]``
    and the components with the bound values among their values (every problem recorded)."""
    raw = data.get("parameters")
    if raw is None:
        return (), comps
    if not isinstance(raw, dict):
        check.add(("parameters",), "expected a mapping of system parameter names")
        return (), comps
    bound_at: dict[str, str] = {}  # comp.var -> the binding's key path
    out = []
    for name, spec in raw.items():
        path = ("parameters", str(name))
        if not isinstance(name, str) or not NAME.match(name):
            check.add(path, "expected a name of letters, digits and '_', not starting with a digit")
            continue
        spec = check.keys(spec, KEYS, path)
        bindings = _bindings(name, spec.get("bind"), path, comps, data, bound_at, check)
        unit, description = spec.get("unit"), spec.get("description")
        for key, text in (("unit", unit), ("description", description)):
            if text is not None and not isinstance(text, str):
                check.add((*path, key), f"expected text, got {text!r}")
                bindings = []
        if not bindings or not _consistent(bindings, unit, path, check):
            continue
        value = _value(spec, bindings, comps, path, check)
        if value is None:
            continue
        unit = bindings[0].target.unit if unit is None else unit
        first = bindings[0].target
        out.append(SystemParameter(name, first.type, value, unit or "", description or "",
                                   tuple(bindings)))  # fmt: skip
    return tuple(out), _bind(out, comps, check)


def _bindings(name, raw, path, comps, data, bound_at, check: Problems) -> list[Binding]:
    """The checked entries of ``bind`` ([] when any is wrong: each problem recorded)."""
    bp = (*path, "bind")
    if isinstance(raw, str):
        raw = [raw]
    if not isinstance(raw, list) or not raw:
        check.add(bp, "expected a list of the parameters it sets: comp.var or {to: comp.var, "
                  "factor, offset}")  # fmt: skip
        return []
    out, ok = [], True
    for i, item in enumerate(raw):
        ip = (*bp, str(i))
        factor, offset = 1.0, 0.0
        if isinstance(item, dict):
            check.keys(item, BINDING_KEYS, ip)
            factor = check.number(item, "factor", ip, 1.0)
            offset = check.number(item, "offset", ip, 0.0)
            item = item.get("to")
        var = lookup(item.strip() if isinstance(item, str) else item, ip, comps, check)
        if var is None or factor is None or offset is None:
            ok = False
            continue
        problems = _target_problems(var, factor, offset)
        if var.full in bound_at:
            problems.append(f"{var.full} is bound already ({bound_at[var.full]})")
        for problem in problems:
            check.add(ip, problem)
        set_at = _set_directly(data, var)
        if set_at is not None:
            check.add(set_at, f"{var.full} is set by the system parameter {name} "
                      f"({'.'.join(ip)}): set that (--set parameters.{name}=VALUE), or leave "
                      f"{var.full} out of its bind")  # fmt: skip
        bound_at.setdefault(var.full, ".".join(ip))
        ok = ok and not problems and set_at is None
        out.append(Binding(var, factor, offset))
    return out if ok else []


def _target_problems(var: Variable, factor: float, offset: float) -> list[str]:
    if var.causality != "parameter" or var.variability == "constant":
        return [f"expected a parameter; {var.full} is {var.variability} {var.causality}"]
    if not TYPES[var.type].supported:
        return [f"{var.full} is a {var.type} variable: not supported by this master"]
    if (factor, offset) != (1.0, 0.0) and TYPES[var.type].family != "Real":
        return [f"factor/offset need a Real parameter, {var.full} is {var.type}"]
    if factor == 0.0:
        return ["expected a factor != 0 (the system parameter would not reach the parameter)"]
    return []


def _set_directly(data: dict, var: Variable) -> tuple | None:
    """The key path where the config sets ``var`` itself (parameters, start or --set)."""
    spec = (data.get("components") or {}).get(var.component)
    for key in ("parameters", "start", "set"):
        given = spec.get(key) if isinstance(spec, dict) else None
        if isinstance(given, dict) and var.name in given:
            return ("components", var.component, key, var.name)
    return None


def _consistent(bindings: list[Binding], unit, path: tuple, check: Problems) -> bool:
    """One type family for all the bound parameters, and one unit where no factor/offset
    converts."""
    first = bindings[0].target
    given, unit = unit is not None, first.unit if unit is None else unit
    ok = True
    for i, b in enumerate(bindings):
        var, ip = b.target, (*path, "bind", str(i))
        where = (*path, "unit") if given else ip  # the key that disagrees
        if TYPES[var.type].family != TYPES[first.type].family:
            check.add(ip, f"type mismatch: {var.full} is {var.type}, the system parameter "
                      f"{first.type} (as {first.full})")  # fmt: skip
            ok = False
        elif (b.factor, b.offset) == (1.0, 0.0) and var.unit and unit and var.unit != unit:
            check.add(where, f"unit mismatch: {var.full} is in {var.unit}, the system parameter "
                      f"in {unit} (give bind.{i} a factor/offset that converts)")  # fmt: skip
            ok = False
    return ok


def _value(spec: dict, bindings: list[Binding], comps: dict, path: tuple, check: Problems):
    """The system parameter's value: ``value`` as its type, else the bound parameters' common
    default (module docstring); None with the problem recorded."""
    first = bindings[0].target
    if spec.get("value") is not None:
        try:
            return convert(spec["value"], first.type, dict(first.items))
        except ValueError as error:
            check.add((*path, "value"), str(error))
            return None
    real = TYPES[first.type].family == "Real"
    defaults = []
    for b in bindings:
        var = b.target
        described = next(v for v in comps[var.component].description.modelVariables
                         if v.name == var.name)  # fmt: skip
        start = start_value(described, var.type)
        if start is None:
            check.add((*path, "value"), f"required: {var.full} has no start value to take it from")
            return None
        defaults.append((var.full, (start - b.offset) / b.factor if real else start))
    value = defaults[0][1]
    if any(not _agree(d, value, real) for _, d in defaults):
        listed = ", ".join(f"{n} {d!r}" for n, d in defaults)
        check.add((*path, "value"), f"required: the bound parameters' defaults differ ({listed})")
        return None
    return value


def _agree(a, b, real: bool) -> bool:
    return math.isclose(a, b, rel_tol=AGREE, abs_tol=0.0) if real else a == b


def bound_value(parameter: SystemParameter, binding: Binding):
    """What ``binding`` sets: ``factor value + offset`` (the value itself when they are 1
    and 0, to the bit)."""
    if (binding.factor, binding.offset) == (1.0, 0.0):
        return parameter.value
    return binding.factor * parameter.value + binding.offset


def _bind(parameters, comps: dict, check: Problems) -> dict:
    """``comps`` with each bound value among its component's values (replacing a value the
    loader gave itself, such as the seed)."""
    values: dict[str, dict] = {}
    for parameter in parameters:
        refused: dict[str, list] = {}  # a message -> the bindings (index, variable) it is of
        for i, binding in enumerate(parameter.bindings):
            var = binding.target
            try:
                value = value_of(bound_value(parameter, binding), var)
            except ValueError as error:
                refused.setdefault(str(error), []).append((i, var.full))
                continue
            values.setdefault(var.component, {})[var.name] = value
        # one value refused alike by several bindings is one problem, on one line
        for message, where in refused.items():
            names = ", ".join(full for _, full in where)
            check.add(("parameters", parameter.name, "bind", str(where[0][0])),
                      f"{names}: {message}")  # fmt: skip
    out = dict(comps)
    for name, bound in values.items():
        comp = comps[name]
        merged = {**dict(comp.values), **bound}
        out[name] = dataclasses.replace(comp, values=tuple(merged.items()))
    return out
