"""The config: YAML -> checked, resolved system (libcosim's ``system_structure``).

:func:`load` reads a YAML file (or takes a dict), merges what it ``extends``/``include``s,
applies ``--set`` overrides, reads every FMU's model description with fmpy, and checks the
whole system before any FMU is instantiated. Every problem is collected and raised at once as
a :class:`ValidationError`, one line each: ``<file>: <key path>: <what was expected>
(did you mean ...?)``. The result is a tree of frozen dataclasses (:class:`System`).

The schema is documented in ``docs/config.md``.
"""

from __future__ import annotations

import copy
import fnmatch
import math
from pathlib import Path
from typing import Any

from .errors import FmuError, ValidationError
from .loader import (
    TOP_KEYS,
    Origins,
    absolute_fmus,
    apply_overrides,
    check_tree,
    close,
    load_file,
    merge,
    parent_files,
)
from .structure import Component, Connection, Event, Experiment, System, Variable

ALGORITHMS = ("gauss-seidel", "jacobi")
EXPERIMENT_KEYS = (
    "start",
    "stop",
    "step",
    "seed",
    "algorithm",
    "init_iterations",
    "init_tolerance",
    "step_timeout",
)
COMPONENT_KEYS = ("fmu", "multiple", "parameters", "start")
CONNECTION_KEYS = ("from", "to", "factor", "offset")
RECORD_KEYS = ("variables", "interval")
EVENT_KEYS = ("at", "until", "set", "name")
TYPES = ("Real", "Integer", "Boolean")
DEFAULTS = {
    "start": 0.0,
    "step": 1e-3,
    "seed": 0,
    "algorithm": "gauss-seidel",
    "init_iterations": 100,
    "init_tolerance": 1e-10,
}


# -- checking -------------------------------------------------------------------------------


class _Checker:
    def __init__(self, origins: Origins):
        self.origins = origins
        self.problems: list[str] = []
        self.warnings: list[str] = []

    def problem(self, path: tuple, message: str) -> None:
        key = ".".join(path)
        line = f"{self.origins.of(path)}: {key}: {message}"
        # one line each, whatever a key holds: control characters are written escaped
        self.problems.append("".join(c if c.isprintable() else repr(c)[1:-1] for c in line))

    def keys(self, data, allowed, path: tuple) -> dict:
        if data is None:
            return {}
        if not isinstance(data, dict):
            self.problem(path, f"expected a mapping, got {type(data).__name__}")
            return {}
        for key in data:
            if key not in allowed:
                self.problem((*path, str(key)), f"unknown key{close(key, allowed)}")
        return data

    def number(self, data, key, path, default=None, positive=False):
        value = data.get(key, default)
        if value is None:
            self.problem((*path, key), "expected a number (required)")
            return None
        if isinstance(value, bool) or not isinstance(value, int | float):
            self.problem((*path, key), f"expected a number, got {value!r}")
            return None
        if not math.isfinite(value):
            self.problem((*path, key), f"expected a finite number, got {value!r}")
            return None
        if positive and value <= 0:
            self.problem((*path, key), f"expected a number > 0, got {value!r}")
            return None
        return float(value)

    def integer(self, data, key, path, default=None, minimum=None):
        value = data.get(key, default)
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if isinstance(value, bool) or not isinstance(value, int):
            self.problem((*path, key), f"expected an integer, got {value!r}")
            return None
        if minimum is not None and value < minimum:
            what = "a positive integer" if minimum == 1 else f"an integer >= {minimum}"
            self.problem((*path, key), f"expected {what}, got {value!r}")
            return None
        return value


def convert(value, kind: str):
    """``value`` as FMI type ``kind``, or raise ValueError saying what was expected."""
    if kind == "Real":
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ValueError(f"expected a Real (number), got {value!r}")
        return float(value)
    if kind == "Integer":
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"expected an Integer, got {value!r}")
        return value
    if kind == "Boolean":
        if isinstance(value, bool) or value in (0, 1):
            return bool(value)
        raise ValueError(f"expected a Boolean (true/false), got {value!r}")
    raise ValueError(f"type {kind} is not supported (Real, Integer, Boolean)")


def _resolve_fmu(spec, path: tuple, check: _Checker):
    from fmus import MODELS

    from .slave import unpacked

    if not isinstance(spec, str) or not spec:
        check.problem(path, "expected a project model name or a path to an .fmu file")
        return None, None
    if spec in MODELS:
        from fmus.build import fmu_path

        fmu = fmu_path(spec)
    elif "/" in spec or spec.endswith(".fmu"):
        fmu = Path(spec)
        if not fmu.is_file():
            check.problem(path, f"no such FMU file {spec}")
            return None, None
    else:
        check.problem(
            path,
            f"unknown model {spec!r}: expected one of {sorted(MODELS)} "
            f"or a path to an .fmu file{close(spec, MODELS)}",
        )
        return None, None
    try:
        _folder, description = unpacked(fmu)
    except FmuError as error:
        check.problem(path, str(error))
        return None, None
    return fmu, description


def _variable(name: str, component: str, description) -> Variable | None:
    for v in description.modelVariables:
        if v.name == name:
            return Variable(component, v.name, v.type, v.causality, v.variability, v.valueReference)
    return None


def _lookup(text, path: tuple, comps: dict, check: _Checker) -> Variable | None:
    """``comp.var`` -> Variable, with a problem (and a suggestion) when unknown."""
    if not isinstance(text, str) or "." not in text:
        check.problem(path, f"expected component.variable, got {text!r}")
        return None
    comp, _, name = text.partition(".")
    if comp not in comps:
        check.problem(path, f"unknown component {comp!r}{close(comp, comps)}")
        return None
    component = comps[comp]
    if component is None:  # its FMU already failed to load
        return None
    var = component.variables.get(name)
    if var is None:
        check.problem(
            path, f"component {comp} has no variable {name!r}{close(name, component.variables)}"
        )
    return var


def _ticks(value: float, start: float, step: float) -> int | None:
    ticks = (value - start) / step
    whole = round(ticks)
    return whole if abs(ticks - whole) <= 1e-9 * max(1.0, abs(ticks)) else None


def check_system(data: dict, origins: Origins, source: str) -> System:  # noqa: C901
    check = _Checker(origins)
    check.keys(data, TOP_KEYS, ())

    # experiment
    exp = check.keys(data.get("experiment"), EXPERIMENT_KEYS, ("experiment",))
    p = ("experiment",)
    start = check.number(exp, "start", p, DEFAULTS["start"])
    # a non-mapping experiment is one problem, not also a missing stop
    raw_exp = data.get("experiment")
    stop = check.number(exp, "stop", p) if raw_exp is None or isinstance(raw_exp, dict) else None
    step = check.number(exp, "step", p, DEFAULTS["step"], positive=True)
    seed = check.integer(exp, "seed", p, DEFAULTS["seed"])
    iterations = check.integer(exp, "init_iterations", p, DEFAULTS["init_iterations"], 1)
    tolerance = check.number(exp, "init_tolerance", p, DEFAULTS["init_tolerance"])
    step_timeout = None
    if exp.get("step_timeout") is not None:
        step_timeout = check.number(exp, "step_timeout", p, positive=True)
    algorithm = exp.get("algorithm", DEFAULTS["algorithm"])
    if algorithm not in ALGORITHMS:
        check.problem(
            (*p, "algorithm"),
            f"expected one of {', '.join(ALGORITHMS)}, got "
            f"{algorithm!r}{close(algorithm, ALGORITHMS)}",
        )
    ticks = None
    if start is not None and stop is not None:
        if stop <= start:
            check.problem((*p, "stop"), f"expected stop > start ({start:g}), got {stop:g}")
        elif step is not None:
            ticks = _ticks(stop, start, step)
            if ticks is None:
                check.problem(
                    (*p, "stop"),
                    f"expected start + a whole number of steps ({step:g} s), got {stop:g}",
                )

    # components
    raw_components = data.get("components")
    if not isinstance(raw_components, dict) or not raw_components:
        check.problem(("components",), "expected a mapping of component names (at least one)")
        raw_components = {}
    comps: dict[str, Any] = {}
    parts = []
    for index, (name, spec) in enumerate(raw_components.items()):
        cp = ("components", str(name))
        spec = check.keys(spec, (*COMPONENT_KEYS, "set"), cp)
        if "." in str(name):
            check.problem(cp, "expected a component name without '.'")
        multiple = check.integer(spec, "multiple", cp, 1, minimum=1)
        fmu, description = _resolve_fmu(spec.get("fmu"), (*cp, "fmu"), check)
        if description is None:
            comps[name] = None
            continue
        variables = {
            v.name: _variable(v.name, name, description)
            for v in description.modelVariables
            if v.type in TYPES
        }
        values = _component_values(name, index, spec, variables, seed, check)
        if multiple and ticks is not None and ticks % multiple:
            check.warnings.append(
                f"component {name}: stop is not a whole number of its steps "
                f"(multiple {multiple}); its last step is skipped"
            )
        comps[name] = Component(name, fmu, multiple or 1, values, variables, description)
        parts.append(comps[name])

    connections = _connections(data.get("connections"), comps, check)
    record, record_every = _record(data.get("record"), comps, step, check)
    events = _events(data.get("events"), comps, connections, start, step, ticks, check)
    mission = _mission(data.get("mission"), comps, check)

    fed = {c.target.full for c in connections}
    for comp in parts:
        free = [v for v in comp.variables.values() if v.causality == "input" and v.full not in fed]
        if free:
            check.warnings.append(
                f"component {comp.name}: unconnected inputs {', '.join(v.name for v in free)}"
            )
    if check.problems:
        raise ValidationError(check.problems)
    experiment = Experiment(
        start, stop, step, ticks, seed, algorithm, iterations, tolerance, step_timeout
    )
    return System(
        source,
        experiment,
        tuple(parts),
        tuple(connections),
        tuple(record),
        record_every,
        tuple(events),
        tuple(check.warnings),
        data,
        mission,
    )


MISSION_KEYS = ("roles", "figures", "lock_radius", "settle")


def _mission(raw, comps, check) -> dict | None:
    """``mission: {roles: {uav: name, ...}, figures: true, lock_radius: 0.3, settle: 20}``."""
    if raw is None:
        return None
    from .metrics import DEFAULT_ROLES

    raw = check.keys(raw, MISSION_KEYS, ("mission",))
    roles = {**DEFAULT_ROLES, **(raw.get("roles") or {})}
    for role, name in roles.items():
        path = ("mission", "roles", role)
        if role not in DEFAULT_ROLES:
            check.problem(path, f"unknown role {role!r}{close(role, DEFAULT_ROLES)}")
        elif name not in comps:
            check.problem(path, f"expected a component name, got {name!r}{close(name, comps)}")
    figures = raw.get("figures", True)
    if not isinstance(figures, bool):
        check.problem(("mission", "figures"), f"expected true or false, got {figures!r}")
    lock_radius = check.number(raw, "lock_radius", ("mission",), 0.3, positive=True)
    settle = check.number(raw, "settle", ("mission",), 20.0)
    return {
        "roles": roles,
        "figures": figures is True,
        "lock_radius": lock_radius,
        "settle": settle,
    }


def _component_values(name, index, spec, variables, seed, check) -> tuple:
    cp = ("components", str(name))
    values: dict[str, Any] = {}
    for key in ("parameters", "start", "set"):
        given = spec.get(key) or {}
        if not isinstance(given, dict):
            check.problem((*cp, key), "expected a mapping of variable names to values")
            continue
        for var_name, value in given.items():
            vp = (*cp, key, str(var_name))
            var = variables.get(var_name)
            if var is None:
                check.problem(
                    vp,
                    f"component {name} has no variable {var_name!r}{close(var_name, variables)}",
                )
                continue
            kind = {"parameters": ("parameter",), "start": ("input", "local")}.get(
                key, ("parameter", "input", "local")
            )
            if var.causality not in kind or var.variability == "constant":
                expected = "a parameter" if key == "parameters" else "a parameter or an input"
                if key == "start":
                    expected = "an input (set parameters under parameters:)"
                check.problem(
                    vp,
                    f"expected {expected}; {name}.{var_name} is {var.variability} {var.causality}",
                )
                continue
            try:
                values[var_name] = convert(value, var.type)
            except ValueError as error:
                check.problem(vp, str(error))
    auto = variables.get("seed")
    if (
        auto is not None
        and auto.type == "Integer"
        and auto.causality == "parameter"
        and "seed" not in values
        and seed is not None
    ):
        values["seed"] = seed + index  # documented in docs/config.md
    return tuple(values.items())


def _connections(raw, comps, check) -> list[Connection]:
    if raw is None:
        return []
    if not isinstance(raw, list):
        check.problem(("connections",), "expected a list of 'a.out -> b.in' entries")
        return []
    out, fed = [], {}
    for i, item in enumerate(raw):
        path = ("connections", str(i))
        factor, offset = 1.0, 0.0
        if isinstance(item, str):
            src, arrow, dst = item.partition("->")
            if not arrow:
                check.problem(path, f"expected 'a.out -> b.in', got {item!r}")
                continue
        elif isinstance(item, dict):
            check.keys(item, CONNECTION_KEYS, path)
            src, dst = item.get("from"), item.get("to")
            factor = check.number(item, "factor", path, 1.0)
            offset = check.number(item, "offset", path, 0.0)
        else:
            check.problem(path, f"expected 'a.out -> b.in' or a mapping, got {item!r}")
            continue
        src = src.strip() if isinstance(src, str) else src
        dst = dst.strip() if isinstance(dst, str) else dst
        source = _lookup(src, path, comps, check)
        target = _lookup(dst, path, comps, check)
        if source is None or target is None:
            continue
        bad = False
        if source.causality not in ("output", "parameter", "calculatedParameter", "local"):
            check.problem(
                path, f"{source.full} is an {source.causality}: expected an output as the source"
            )
            bad = True
        if target.causality != "input":
            check.problem(
                path, f"{target.full} is an {target.causality}: expected an input as the target"
            )
            bad = True
        if source.type != target.type:
            check.problem(
                path,
                f"type mismatch: {source.full} is {source.type}, {target.full} is {target.type}",
            )
            bad = True
        if (factor, offset) != (1.0, 0.0) and source.type != "Real":
            check.problem(
                path, f"factor/offset need Real variables, {source.full} is {source.type}"
            )
            bad = True
        if target.full in fed:
            check.problem(
                path, f"input {target.full} is already connected (connections.{fed[target.full]})"
            )
            bad = True
        if bad or factor is None or offset is None:
            continue
        fed[target.full] = i
        out.append(Connection(source, target, factor, offset))
    return out


def _record(raw, comps, step, check):
    raw = check.keys(raw, RECORD_KEYS, ("record",))
    every = 1
    if "interval" in raw:
        interval = check.number(raw, "interval", ("record",), positive=True)
        if interval is not None and step is not None:
            every = _ticks(interval, 0.0, step)
            if not every:
                check.problem(
                    ("record", "interval"),
                    f"expected a whole multiple of the step ({step:g} s), got {interval:g}",
                )
                every = 1
    patterns = raw.get("variables")
    everything = [v for c in comps.values() if c for v in c.variables.values()]
    if patterns is None:
        return [v for v in everything if v.causality == "output"], every
    if isinstance(patterns, str):
        patterns = [patterns]
    if not isinstance(patterns, list):
        check.problem(("record", "variables"), "expected a list of glob patterns")
        return [], every
    chosen: dict[str, Variable] = {}
    names = [v.full for v in everything]
    for i, pattern in enumerate(patterns):
        path = ("record", "variables", str(i))
        if not isinstance(pattern, str):
            check.problem(path, f"expected a glob pattern such as plant.*, got {pattern!r}")
            continue
        matched = [v for v in everything if fnmatch.fnmatchcase(v.full, pattern)]
        if not matched:
            head = pattern.partition(".")[0]
            hint = close(head, comps) if head not in comps else close(pattern, names)
            check.problem(path, f"pattern {pattern!r} matches no variable{hint}")
        for v in matched:
            chosen.setdefault(v.full, v)
    return list(chosen.values()), every


def _events(raw, comps, connections, start, step, ticks, check) -> list[Event]:
    if raw is None:
        return []
    if not isinstance(raw, list):
        check.problem(("events",), "expected a list of {at, until, set} entries")
        return []
    connected = {c.target.full for c in connections}
    out = []
    for i, item in enumerate(raw):
        path = ("events", str(i))
        item = check.keys(item, EVENT_KEYS, path)
        at = check.number(item, "at", path)
        until = check.number(item, "until", path, float("nan")) if "until" in item else None
        if at is None or start is None or step is None:
            continue
        tick = _ticks(at, start, step)
        end = _ticks(until, start, step) if until is not None else None
        if tick is None or tick < 0 or (ticks is not None and tick > ticks):
            check.problem(
                (*path, "at"), f"expected a time on the step grid within the experiment, got {at:g}"
            )
            continue
        if until is not None and (end is None or end <= tick):
            check.problem(
                (*path, "until"),
                f"expected a time on the step grid after at ({at:g}), got {until:g}",
            )
            continue
        sets = item.get("set")
        if not isinstance(sets, dict) or not sets:
            check.problem((*path, "set"), "expected a mapping comp.var: value")
            continue
        for key, value in sets.items():
            vp = (*path, "set", str(key))
            var = _lookup(key, vp, comps, check)
            if var is None:
                continue
            if not (
                var.causality == "input"
                or (var.causality == "parameter" and var.variability == "tunable")
            ):
                check.problem(
                    vp,
                    f"expected an input or a tunable parameter; {var.full} is "
                    f"{var.variability} {var.causality}",
                )
                continue
            try:
                value = convert(value, var.type)
            except ValueError as error:
                check.problem(vp, str(error))
                continue
            out.append(Event(tick, end, var, value, var.full in connected))
    return sorted(out, key=lambda e: e.tick)


def load(config, overrides=None, **updates) -> System:
    """Load and check ``config`` (a YAML or ``.ssp`` path, or a dict) with ``overrides`` (``--set``
    strings or a dict of dotted keys) and keyword ``updates`` (``stop=5.0`` sets
    ``experiment.stop``). Raises :class:`ConfigError` / :class:`ValidationError`."""
    origins = Origins()
    if isinstance(config, dict):
        source = "<dict>"
        check_tree(config, source)
        data = copy.deepcopy(config)
        for key in ("extends", "include"):
            parents = data.pop(key, None)
            for parent in parent_files(parents, source, key) if parents is not None else ():
                data = merge(load_file(Path(parent), origins), data)
        absolute_fmus(data, Path.cwd())
        origins.mark(data, source)
    elif str(config).endswith(".ssp"):  # an SSP archive (orchestrator/ssp.py)
        from .ssp import read_ssp

        source = str(config)
        data = read_ssp(config)
        origins.mark(data, source)
    else:
        source = str(config)
        data = load_file(Path(config), origins)
    data = apply_overrides(data, overrides or [], origins)
    exp_updates = {f"experiment.{k}": v for k, v in updates.items() if v is not None}
    if exp_updates:
        data = apply_overrides(data, exp_updates, origins)
        for key in exp_updates:
            origins.files[tuple(key.split("."))] = "<argument>"
    return check_system(data, origins, source)
