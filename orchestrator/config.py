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
import difflib
import fnmatch
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from .errors import ConfigError, FmuError, ValidationError

ALGORITHMS = ("gauss-seidel", "jacobi")
TOP_KEYS = ("extends", "include", "experiment", "components", "connections", "record", "events")
EXPERIMENT_KEYS = (
    "start",
    "stop",
    "step",
    "seed",
    "algorithm",
    "init_iterations",
    "init_tolerance",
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


# -- the resolved system --------------------------------------------------------------------


@dataclass(frozen=True)
class Experiment:
    start: float
    stop: float
    step: float
    ticks: int  # number of base steps from start to stop
    seed: int
    algorithm: str
    init_iterations: int
    init_tolerance: float

    def time(self, tick: int) -> float:
        """Simulated time of ``tick`` (never accumulated: no drift)."""
        return self.start + tick * self.step


@dataclass(frozen=True)
class Variable:
    component: str
    name: str
    type: str
    causality: str
    variability: str
    reference: int

    @property
    def full(self) -> str:
        return f"{self.component}.{self.name}"


@dataclass(frozen=True)
class Component:
    name: str
    fmu: Path
    multiple: int
    values: tuple[tuple[str, Any], ...]  # parameters and start values, in order
    variables: dict = field(compare=False, repr=False)  # name -> Variable
    description: Any = field(compare=False, repr=False)  # fmpy ModelDescription


@dataclass(frozen=True)
class Connection:
    source: Variable
    target: Variable
    factor: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True)
class Event:
    tick: int
    end_tick: int | None  # None: the value stays
    variable: Variable
    value: Any
    connected: bool  # an input fed by a connection: the event overrides the connection


@dataclass(frozen=True)
class System:
    source: str
    experiment: Experiment
    components: tuple[Component, ...]
    connections: tuple[Connection, ...]
    record: tuple[Variable, ...]
    record_every: int  # ticks between recorded rows
    events: tuple[Event, ...]
    warnings: tuple[str, ...]
    resolved: dict = field(compare=False, repr=False)  # the merged config, as data

    def component(self, name: str) -> Component:
        return next(c for c in self.components if c.name == name)


# -- loading and merging --------------------------------------------------------------------


class _Origins:
    """Which file set each key path (for messages)."""

    def __init__(self):
        self.files: dict[tuple, str] = {}

    def mark(self, data, where: str, prefix: tuple = ()) -> None:
        self.files[prefix] = where
        if isinstance(data, dict):
            for key, value in data.items():
                self.mark(value, where, (*prefix, str(key)))
        elif isinstance(data, list):
            for i, value in enumerate(data):
                self.mark(value, where, (*prefix, str(i)))

    def of(self, path: tuple) -> str:
        while path and path not in self.files:
            path = path[:-1]
        return self.files.get(path, "<config>")


def _merge(base: dict, over: dict) -> dict:
    """Deep merge: mappings merge key by key, anything else in ``over`` replaces."""
    out = dict(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def _read_yaml(path: Path) -> dict:
    try:
        text = path.read_text()
    except OSError as error:
        raise ConfigError(f"{path}: cannot read: {error.strerror or error}") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        problem = getattr(error, "problem", None) or str(error).splitlines()[0]
        raise ConfigError(f"{path}: {where}YAML syntax error: {problem}") from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping at the top level")
    return data


def _absolute_fmus(data: dict, folder: Path) -> None:
    """Make FMU paths (not project model names) relative to the file that names them."""
    for spec in (data.get("components") or {}).values():
        if isinstance(spec, dict) and isinstance(spec.get("fmu"), str):
            fmu = spec["fmu"]
            if ("/" in fmu or fmu.endswith(".fmu")) and not Path(fmu).is_absolute():
                spec["fmu"] = str((folder / fmu).resolve())


def _load_file(path: Path, origins: _Origins, seen: tuple = ()) -> dict:
    path = path.resolve() if path.exists() else path
    if path in seen:
        raise ConfigError(f"{path}: extends itself (through {' -> '.join(map(str, seen))})")
    data = _read_yaml(path)
    _absolute_fmus(data, path.parent)
    merged: dict = {}
    for key in ("extends", "include"):
        parents = data.pop(key, None)
        if parents is None:
            continue
        for parent in [parents] if isinstance(parents, str) else list(parents):
            merged = _merge(merged, _load_file(path.parent / str(parent), origins, (*seen, path)))
    origins.mark(data, str(path))
    return _merge(merged, data)


def parse_value(text: str):
    """A ``--set`` value: YAML scalar syntax (``0.7``, ``true``, ``3``, ``[1, 2]``)."""
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError:
        return text


def apply_overrides(data: dict, overrides, origins: _Origins) -> dict:
    """``comp.var=value`` sets a component's parameter or start value; ``experiment.stop=5``
    (or any other top-level dotted path) sets that key. ``overrides`` is a list of strings or
    a mapping of dotted keys to values."""
    items = overrides.items() if isinstance(overrides, dict) else None
    if items is None:
        items = []
        for text in overrides or ():
            key, sep, value = str(text).partition("=")
            if not sep or "." not in key:
                raise ConfigError(f"--set {text}: expected comp.var=value")
            items.append((key.strip(), parse_value(value.strip())))
    data = copy.deepcopy(data)
    for key, value in items:
        head, _, rest = key.partition(".")
        if head in TOP_KEYS:
            path = [head, *rest.split(".")]
        else:
            known = data.get("components") or {}
            if head not in known:
                raise ValidationError(
                    [f"--set: {key}: unknown component {head!r}{_close(head, known)}"]
                )
            path = ["components", head, "set", rest]  # classified later by causality
        node = data
        for part in path[:-1]:
            node = node.setdefault(part, {}) if isinstance(node, dict) else {}
        if isinstance(node, dict):
            node[path[-1]] = value
        origins.files[tuple(path)] = "--set"
    return data


# -- checking -------------------------------------------------------------------------------


def _close(word: str, choices) -> str:
    found = difflib.get_close_matches(str(word), [str(c) for c in choices], n=1, cutoff=0.6)
    return f" (did you mean {found[0]}?)" if found else ""


class _Checker:
    def __init__(self, origins: _Origins):
        self.origins = origins
        self.problems: list[str] = []
        self.warnings: list[str] = []

    def problem(self, path: tuple, message: str) -> None:
        key = ".".join(path)
        self.problems.append(f"{self.origins.of(path)}: {key}: {message}")

    def keys(self, data, allowed, path: tuple) -> dict:
        if data is None:
            return {}
        if not isinstance(data, dict):
            self.problem(path, f"expected a mapping, got {type(data).__name__}")
            return {}
        for key in data:
            if key not in allowed:
                self.problem((*path, str(key)), f"unknown key{_close(key, allowed)}")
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
            f"or a path to an .fmu file{_close(spec, MODELS)}",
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
        check.problem(path, f"unknown component {comp!r}{_close(comp, comps)}")
        return None
    component = comps[comp]
    if component is None:  # its FMU already failed to load
        return None
    var = component.variables.get(name)
    if var is None:
        check.problem(
            path, f"component {comp} has no variable {name!r}{_close(name, component.variables)}"
        )
    return var


def _ticks(value: float, start: float, step: float) -> int | None:
    ticks = (value - start) / step
    whole = round(ticks)
    return whole if abs(ticks - whole) <= 1e-9 * max(1.0, abs(ticks)) else None


def check_system(data: dict, origins: _Origins, source: str) -> System:  # noqa: C901
    check = _Checker(origins)
    check.keys(data, TOP_KEYS, ())

    # experiment
    exp = check.keys(data.get("experiment"), EXPERIMENT_KEYS, ("experiment",))
    p = ("experiment",)
    start = check.number(exp, "start", p, DEFAULTS["start"])
    stop = check.number(exp, "stop", p)
    step = check.number(exp, "step", p, DEFAULTS["step"], positive=True)
    seed = check.integer(exp, "seed", p, DEFAULTS["seed"])
    iterations = check.integer(exp, "init_iterations", p, DEFAULTS["init_iterations"], 1)
    tolerance = check.number(exp, "init_tolerance", p, DEFAULTS["init_tolerance"])
    algorithm = exp.get("algorithm", DEFAULTS["algorithm"])
    if algorithm not in ALGORITHMS:
        check.problem(
            (*p, "algorithm"),
            f"expected one of {', '.join(ALGORITHMS)}, got "
            f"{algorithm!r}{_close(algorithm, ALGORITHMS)}",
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

    fed = {c.target.full for c in connections}
    for comp in parts:
        free = [v for v in comp.variables.values() if v.causality == "input" and v.full not in fed]
        if free:
            check.warnings.append(
                f"component {comp.name}: unconnected inputs {', '.join(v.name for v in free)}"
            )
    if check.problems:
        raise ValidationError(check.problems)
    experiment = Experiment(start, stop, step, ticks, seed, algorithm, iterations, tolerance)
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
    )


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
                    f"component {name} has no variable {var_name!r}{_close(var_name, variables)}",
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
            hint = _close(head, comps) if head not in comps else _close(pattern, names)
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
    """Load and check ``config`` (a YAML path or a dict) with ``overrides`` (``--set``
    strings or a dict of dotted keys) and keyword ``updates`` (``stop=5.0`` sets
    ``experiment.stop``). Raises :class:`ConfigError` / :class:`ValidationError`."""
    origins = _Origins()
    if isinstance(config, dict):
        source = "<dict>"
        data = copy.deepcopy(config)
        for key in ("extends", "include"):
            parents = data.pop(key, None)
            for parent in [parents] if isinstance(parents, str) else list(parents or ()):
                data = _merge(_load_file(Path(parent), origins), data)
        _absolute_fmus(data, Path.cwd())
        origins.mark(data, source)
    else:
        source = str(config)
        data = _load_file(Path(config), origins)
    data = apply_overrides(data, overrides or [], origins)
    exp_updates = {f"experiment.{k}": v for k, v in updates.items() if v is not None}
    if exp_updates:
        data = apply_overrides(data, exp_updates, origins)
        for key in exp_updates:
            origins.files[tuple(key.split("."))] = "<argument>"
    return check_system(data, origins, source)
