"""The parts of a config that name variables: ``connections``, ``record`` and ``events``.

Each check takes the raw section, the components by name (None where the FMU failed to load:
its variables are then not looked up again) and the :class:`orchestrator.problems.Problems`
of the config, and returns what it resolved.
"""

from __future__ import annotations

import fnmatch
import math

from ..fmi.types import TYPES, connectable, value_of
from ..problems import Problems, close
from ..structure import Connection, Event, Variable

CONNECTION_KEYS = ("from", "to", "factor", "offset")
RECORD_KEYS = ("variables", "interval")
EVENT_KEYS = ("at", "until", "set", "name")


def ticks_of(value: float, start: float, step: float) -> int | None:
    """The whole number of steps from ``start`` to ``value``, or None if off the grid."""
    ticks = (value - start) / step
    if not math.isfinite(ticks):
        return None
    whole = round(ticks)
    return whole if abs(ticks - whole) <= 1e-9 * max(1.0, abs(ticks)) else None


def lookup(text, path: tuple, comps: dict, check: Problems) -> Variable | None:
    """``comp.var`` -> Variable, with a problem (and a suggestion) when unknown."""
    if not isinstance(text, str) or "." not in text:
        check.add(path, f"expected component.variable, got {text!r}")
        return None
    comp, _, name = text.partition(".")
    if comp not in comps:
        check.add(path, f"unknown component {comp!r}{close(comp, comps)}")
        return None
    component = comps[comp]
    if component is None:  # its FMU already failed to load
        return None
    var = component.variables.get(name)
    if var is None:
        check.add(
            path, f"component {comp} has no variable {name!r}{close(name, component.variables)}"
        )
    return var


def _connection_ends(item, path: tuple, check: Problems):
    """``(source text, target text, factor, offset)`` of one entry, or None."""
    if isinstance(item, str):
        src, arrow, dst = item.partition("->")
        if not arrow:
            check.add(path, f"expected 'a.out -> b.in', got {item!r}")
            return None
        return src.strip(), dst.strip(), 1.0, 0.0
    if isinstance(item, dict):
        check.keys(item, CONNECTION_KEYS, path)
        src, dst = item.get("from"), item.get("to")
        factor = check.number(item, "factor", path, 1.0)
        offset = check.number(item, "offset", path, 0.0)
        src = src.strip() if isinstance(src, str) else src
        dst = dst.strip() if isinstance(dst, str) else dst
        return src, dst, factor, offset
    check.add(path, f"expected 'a.out -> b.in' or a mapping, got {item!r}")
    return None


def _a(word: str) -> str:
    return f"{'an' if word[:1] in 'aeiou' else 'a'} {word}"


def _narrowing(source: Variable, target: Variable) -> str:
    if TYPES[source.type].family == TYPES[target.type].family:
        return f" (a {target.type} cannot hold every {source.type} value)"
    return ""


def _connection_problems(source: Variable, target: Variable, factor, offset) -> list[str]:
    problems = []
    if source.causality not in ("output", "parameter", "calculatedParameter", "local"):
        problems.append(
            f"{source.full} is {_a(source.causality)}: expected an output as the source"
        )
    if target.causality != "input":
        problems.append(f"{target.full} is {_a(target.causality)}: expected an input as the target")
    unsupported = [v for v in (source, target) if not TYPES[v.type].supported]
    for v in unsupported:
        problems.append(f"{v.full} is a {v.type} variable: not supported by this master")
    if not unsupported and not connectable(source.type, target.type):
        problems.append(
            f"type mismatch: {source.full} is {source.type}, {target.full} is {target.type}"
            + _narrowing(source, target)
        )
    if (factor, offset) != (1.0, 0.0) and TYPES[source.type].family != "Real":
        problems.append(f"factor/offset need Real variables, {source.full} is {source.type}")
    elif (
        not problems
        and (factor, offset) == (1.0, 0.0)
        and source.unit
        and target.unit
        and (source.unit != target.unit)
    ):
        problems.append(
            f"unit mismatch: {source.full} is in {source.unit}, {target.full} in {target.unit} "
            "(give the connection a factor/offset that converts, or connect the right variable)"
        )
    return problems


def check_connections(raw, comps: dict, check: Problems) -> list[Connection]:
    if raw is None:
        return []
    if not isinstance(raw, list):
        check.add(("connections",), "expected a list of 'a.out -> b.in' entries")
        return []
    out, fed = [], {}
    for i, item in enumerate(raw):
        path = ("connections", str(i))
        ends = _connection_ends(item, path, check)
        if ends is None:
            continue
        src, dst, factor, offset = ends
        source = lookup(src, path, comps, check)
        target = lookup(dst, path, comps, check)
        if source is None or target is None:
            continue
        problems = _connection_problems(source, target, factor, offset)
        if target.full in fed:
            problems.append(
                f"input {target.full} is already connected (connections.{fed[target.full]})"
            )
        for problem in problems:
            check.add(path, problem)
        if problems or factor is None or offset is None:
            continue
        fed[target.full] = i
        out.append(Connection(source, target, factor, offset))
    return out


def check_record(raw, comps: dict, step, check: Problems):
    """``(variables, every)``: the recorded variables and the ticks between rows."""
    raw = check.keys(raw, RECORD_KEYS, ("record",))
    every = 1
    if "interval" in raw:
        interval = check.number(raw, "interval", ("record",), positive=True)
        if interval is not None and step is not None:
            every = ticks_of(interval, 0.0, step)
            if not every:
                check.add(
                    ("record", "interval"),
                    f"expected a whole multiple of the step ({step:g} s), got {interval:g}",
                )
                every = 1
    patterns = raw.get("variables")
    everything = [v for c in comps.values() if c for v in c.variables.values()]
    if patterns is None:
        outputs = [v for v in everything if v.causality == "output"]
        return _recordable(outputs, check), every
    if isinstance(patterns, str):
        patterns = [patterns]
    if not isinstance(patterns, list):
        check.add(("record", "variables"), "expected a list of glob patterns")
        return [], every
    chosen: dict[str, Variable] = {}
    names = [v.full for v in everything]
    for i, pattern in enumerate(patterns):
        path = ("record", "variables", str(i))
        if not isinstance(pattern, str):
            check.add(path, f"expected a glob pattern such as plant.*, got {pattern!r}")
            continue
        # a variable named exactly so is taken literally (Modelica's r[1] is no glob class)
        exact = [v for v in everything if v.full == pattern]
        matched = exact or [v for v in everything if fnmatch.fnmatchcase(v.full, pattern)]
        if not matched:
            head = pattern.partition(".")[0]
            hint = close(head, comps) if head not in comps else close(pattern, names)
            check.add(path, f"pattern {pattern!r} matches no variable{hint}")
        for v in matched:
            chosen.setdefault(v.full, v)
    return _recordable(list(chosen.values()), check), every


def _recordable(variables: list[Variable], check: Problems) -> list[Variable]:
    """``variables`` without those result.csv cannot hold (Strings, Binaries, Clocks), with a
    warning."""
    left_out = [v for v in variables if not TYPES[v.type].recorded]
    for kind in dict.fromkeys(v.type for v in left_out):
        names = ", ".join(v.full for v in left_out if v.type == kind)
        check.warn(f"record: {names}: {kind} variables are not recorded")
    return [v for v in variables if TYPES[v.type].recorded]


def _event_ticks(item, path, experiment, check: Problems):
    """``(tick, end_tick)`` of an event's ``at``/``until``, or None."""
    at = check.number(item, "at", path)
    until = check.number(item, "until", path, float("nan")) if "until" in item else None
    start, step, ticks = experiment.start, experiment.step, experiment.ticks
    if at is None or start is None or step is None:
        return None
    tick = ticks_of(at, start, step)
    end = ticks_of(until, start, step) if until is not None else None
    if tick is None or tick < 0 or (ticks is not None and tick > ticks):
        check.add(
            (*path, "at"), f"expected a time on the step grid within the experiment, got {at:g}"
        )
        return None
    if ticks is not None and tick == ticks:
        check.add((*path, "at"), f"expected a time before the stop time, got {at:g} (an event "
                  "at the stop time would never act)")  # fmt: skip
        return None
    if until is not None and (end is None or end <= tick):
        check.add(
            (*path, "until"), f"expected a time on the step grid after at ({at:g}), got {until:g}"
        )
        return None
    return tick, end


def check_events(raw, comps: dict, connections, experiment, check: Problems) -> list[Event]:
    if raw is None:
        return []
    if not isinstance(raw, list):
        check.add(("events",), "expected a list of {at, until, set} entries")
        return []
    connected = {c.target.full for c in connections}
    out = []
    for i, item in enumerate(raw):
        path = ("events", str(i))
        item = check.keys(item, EVENT_KEYS, path)
        when = _event_ticks(item, path, experiment, check)
        if when is None:
            continue
        sets = item.get("set")
        if not isinstance(sets, dict) or not sets:
            check.add((*path, "set"), "expected a mapping comp.var: value")
            continue
        for key, value in sets.items():
            vp = (*path, "set", str(key))
            var = lookup(key, vp, comps, check)
            if var is None:
                continue
            if not (
                var.causality == "input"
                or (var.causality == "parameter" and var.variability == "tunable")
            ):
                check.add(
                    vp,
                    f"expected an input or a tunable parameter; {var.full} is "
                    f"{var.variability} {var.causality}",
                )
                continue
            try:
                value = value_of(value, var)
            except ValueError as error:
                check.add(vp, str(error))
                continue
            out.append(Event(when[0], when[1], var, value, var.full in connected))
    return sorted(out, key=lambda e: e.tick)


def warn_unconnected(raw_components, parts, connections, check: Problems) -> None:
    """A warning per component with inputs no connection feeds (their start values hold),
    but for those its ``open`` list names: inputs left open on purpose (a disturbance input,
    a feed-forward the law does not use). A name there that is no input is a problem."""
    fed = {c.target.full for c in connections}
    for comp in parts:
        spec = raw_components.get(comp.name) if isinstance(raw_components, dict) else None
        declared = spec.get("open") if isinstance(spec, dict) else None
        path = ("components", comp.name, "open")
        if declared is None:
            declared = []
        elif not isinstance(declared, list) or not all(isinstance(n, str) for n in declared):
            check.add(path, f"expected a list of input names, got {declared!r}")
            declared = []
        for i, name in enumerate(declared):
            var = comp.variables.get(name)
            if var is None:
                check.add((*path, str(i)), f"component {comp.name} has no variable "
                          f"{name!r}{close(name, comp.variables)}")  # fmt: skip
            elif var.causality != "input":
                article = "an" if var.causality[0] in "aeiou" else "a"
                check.add((*path, str(i)), f"expected an input (left open on purpose), "
                          f"{var.full} is {article} {var.causality}")  # fmt: skip
        free = [v.name for v in comp.variables.values()
                if v.causality == "input" and v.full not in fed and v.name not in declared]
        if free:
            check.warn(f"component {comp.name}: unconnected inputs {', '.join(free)} (list "
                       f"those left open on purpose under components.{comp.name}.open)")
