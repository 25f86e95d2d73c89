"""The config: YAML -> checked, resolved system (libcosim's ``system_structure``).

:func:`load` reads a YAML file or an SSP archive (or takes a dict), merges what it
``extends``/``include``s, applies ``--set`` overrides, reads every FMU's model description with
fmpy, and checks the whole system before any FMU is instantiated. Every problem is collected
and raised at once as a :class:`ValidationError`, one line each: ``<file>: <key path>: <what
was expected> (did you mean ...?)``. The result is a tree of frozen dataclasses
(:class:`orchestrator.structure.System`).

The core knows FMU files only. A caller that has its own models passes ``models``: model name
-> a function returning the FMU file (an application's own FMUs, built on demand say), and
a caller with its own top-level sections passes ``sections``: name ->
:class:`orchestrator.structure.Section`. The schema is documented in ``docs/config.md``.
"""

from __future__ import annotations

import copy
import math
import re
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from ..engine.algorithm import ALGORITHMS
from ..engine.signals import MAX_STEP_TIMEOUT
from ..errors import ConfigError, FmuError
from ..fmi.archive import unpacked
from ..fmi.types import INT_MAX, INT_MIN, TYPES, bound, value_of
from ..problems import Problems, close
from ..structure import Component, Experiment, Section, System, Variable
from .loader import (
    CORE_KEYS,
    Origins,
    absolute_fmus,
    apply_overrides,
    load_file,
    merge,
    parent_files,
    resolve_connections,
)
from .parameters import check_parameters, normalize
from .wiring import check_connections, check_events, check_record, ticks_of, warn_unconnected
from .yaml_text import check_tree

EXPERIMENT_KEYS = (
    "start", "stop", "step", "seed", "algorithm", "init_iterations", "init_tolerance",
    "step_timeout",
)  # fmt: skip
COMPONENT_KEYS = ("fmu", "multiple", "parameters", "start", "set", "open")
DEFAULTS = {
    "start": 0.0,
    "step": 1e-3,
    "seed": 0,
    "algorithm": "gauss-seidel",
    "init_iterations": 100,
    "init_tolerance": 1e-10,
}

Models = Mapping[str, Callable[[], Path]]


def _experiment(data: dict, check: Problems):
    raw = data.get("experiment")
    exp = check.keys(raw, EXPERIMENT_KEYS, ("experiment",))
    p = ("experiment",)
    start = check.number(exp, "start", p, DEFAULTS["start"])
    # a non-mapping experiment is one problem, not also a missing stop
    endless = isinstance(exp.get("stop"), float) and exp.get("stop") == math.inf
    if endless:  # stop: .inf (--stop inf): until stopped, at most MAX_TICKS steps
        stop = math.inf
    else:
        stop = check.number(exp, "stop", p) if raw is None or isinstance(raw, dict) else None
    step = check.number(exp, "step", p, DEFAULTS["step"], positive=True)
    seed = check.integer(exp, "seed", p, DEFAULTS["seed"])
    if seed is not None and not INT_MIN <= seed <= INT_MAX:
        check.add((*p, "seed"), f"expected an integer in [{INT_MIN}, {INT_MAX}], got {seed}")
        seed = None
    iterations = check.integer(exp, "init_iterations", p, DEFAULTS["init_iterations"], 1)
    tolerance = check.number(exp, "init_tolerance", p, DEFAULTS["init_tolerance"])
    if tolerance is not None and tolerance < 0:
        check.add((*p, "init_tolerance"), f"expected a number >= 0, got {tolerance!r}")
    step_timeout = None
    if exp.get("step_timeout") is not None:
        step_timeout = check.number(exp, "step_timeout", p, positive=True,
                                    maximum=MAX_STEP_TIMEOUT)  # fmt: skip
    algorithm = exp.get("algorithm", DEFAULTS["algorithm"])
    names = tuple(ALGORITHMS)  # the engine's registry: an algorithm is added there only
    if algorithm not in names:
        check.add(
            (*p, "algorithm"),
            f"expected one of {', '.join(names)}, got {algorithm!r}{close(algorithm, names)}",
        )
    ticks = None
    if start is not None and stop is not None:
        if stop <= start:
            check.add((*p, "stop"), f"expected stop > start ({start:g}), got {stop:g}")
        elif step is not None and endless:
            ticks = MAX_TICKS  # times up to 1e12 steps resolve to 2e-4 of a step
        elif step is not None:
            ticks = _grid(start, stop, step, check)
    return Experiment(start, stop, step, ticks, seed, algorithm, iterations, tolerance,
                      step_timeout)  # fmt: skip


#: At most this many base steps in a run (the tick counter stays exact far beyond it); an
#: endless run (``stop: .inf``) ends after them at the latest (31 years at a 1 ms step).
MAX_TICKS = 10**12
#: A time grid must resolve its step to this fraction of it in double precision (the times
#: start + k step then stay distinct and within a thousandth of a step of the exact grid).
RESOLUTION = 1e-3
#: Component names: what CSV headers, SSP entries and FMI instance names all accept.
NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_-]*\Z")


def _grid(start: float, stop: float, step: float, check: Problems) -> int | None:
    """The number of base steps from start to stop, or None with the problem recorded: the
    steps must be whole, at most MAX_TICKS, and the times start + k step distinct to
    RESOLUTION of a step in double precision (1e15 s with a 1 ms step is not)."""
    p = ("experiment",)
    count = (stop - start) / step
    if not math.isfinite(count) or count > MAX_TICKS:
        # the key the user set last (a --set or argument), else the one out of scale
        given = [k for k in ("stop", "step", "start")
                 if check.source((*p, k)).startswith(("-", "<a"))]  # fmt: skip
        key = given[0] if given else ("step" if step < 1e-6 else "stop")
        check.add((*p, key), f"expected at most {MAX_TICKS:.0e} steps from start to stop, "
                  f"got {step:g} s steps over {stop - start:g} s")  # fmt: skip
        return None
    spacing = math.ulp(max(abs(start), abs(stop)))
    if spacing > RESOLUTION * step:
        largest = RESOLUTION * step / math.ulp(1.0)
        key = "start" if abs(start) >= abs(stop) else "stop"
        check.add((*p, key), f"times near {max(abs(start), abs(stop)):g} s are {spacing:g} s "
                  f"apart in double precision and cannot resolve the step ({step:g} s): "
                  f"expected |start| and |stop| below {largest:.3g} s")  # fmt: skip
        return None
    ticks = ticks_of(stop, start, step)
    if ticks is None:
        check.add(
            (*p, "stop"), f"expected start + a whole number of steps ({step:g} s), got {stop:g}"
        )
    return ticks


def _resolve_fmu(spec, path: tuple, models: Models, check: Problems):
    """``(fmu, description)`` of a component's ``fmu:`` (a model name or a file), or
    ``(None, None)`` with the problem recorded."""
    if not isinstance(spec, str) or not spec:
        check.add(path, "expected a model name or a path to an .fmu file")
        return None, None
    if spec in models:
        try:
            fmu = Path(models[spec]())
        except ConfigError as error:
            check.add(path, str(error))
            return None, None
    elif "/" in spec or spec.endswith(".fmu"):
        fmu = Path(spec)
        if not fmu.exists():
            check.add(path, f"no such FMU file {spec}")
            return None, None
    else:
        known = f"one of {sorted(models)} or " if models else ""
        check.add(
            path, f"unknown model {spec!r}: expected {known}a path to an .fmu file"
            f"{close(spec, models)}",
        )  # fmt: skip
        return None, None
    try:
        _folder, description = unpacked(fmu)
    except FmuError as error:
        check.add(path, str(error))
        return None, None
    return fmu, description


def variables_of(component: str, description) -> dict[str, Variable]:
    """The variables of a model description that the master handles, by name (not FMI 3.0's
    independent variable: the master's own time, never set nor recorded)."""
    out = {}
    for v in description.modelVariables:
        if v.type in TYPES and v.causality != "independent":
            declared = getattr(v.declaredType, "items", None) or ()
            items = tuple((item.name, int(item.value)) for item in declared)
            unit = v.unit or getattr(v.declaredType, "unit", None) or ""
            low = bound(v.min if v.min is not None else getattr(v.declaredType, "min", None),
                        v.type)  # fmt: skip
            high = bound(v.max if v.max is not None else getattr(v.declaredType, "max", None),
                         v.type)  # fmt: skip
            out[v.name] = Variable(
                component, v.name, v.type, v.causality, v.variability, v.valueReference, items,
                unit, low, high,
            )  # fmt: skip
    return out


def _component_values(name, index, spec, variables, seed, check: Problems) -> tuple:
    cp = ("components", str(name))
    values: dict[str, Any] = {}
    for key in ("parameters", "start", "set"):
        given = spec.get(key) or {}
        if not isinstance(given, dict):
            check.add((*cp, key), "expected a mapping of variable names to values")
            continue
        for var_name, value in given.items():
            vp = (*cp, key, str(var_name))
            var = variables.get(var_name)
            if var is None:
                check.add(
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
                check.add(
                    vp,
                    f"expected {expected}; {name}.{var_name} is {var.variability} {var.causality}",
                )
                continue
            try:
                values[var_name] = value_of(value, var)
            except ValueError as error:
                check.add(vp, str(error))
    auto = variables.get("seed")
    if (
        auto is not None
        and TYPES[auto.type].family == "Integer"
        and auto.causality == "parameter"
        and "seed" not in values
        and seed is not None
    ):
        values["seed"] = seed + index  # documented in docs/config.md
    return tuple(values.items())


def _components(data: dict, experiment: Experiment, models: Models, check: Problems):
    """``(by_name, resolved)``: every component name -> Component (None where its FMU failed
    to load), and the resolved ones in declaration order."""
    raw = data.get("components")
    if not isinstance(raw, dict) or not raw:
        check.add(("components",), "expected a mapping of component names (at least one)")
        raw = {}
    comps: dict[str, Component | None] = {}
    seed = experiment.seed
    if seed is not None and seed + len(raw) - 1 > INT_MAX:
        check.add(("experiment", "seed"), f"expected at most {INT_MAX - len(raw) + 1} (the "
                  f"component declared last gets seed + {len(raw) - 1}), got {seed}")  # fmt: skip
        seed = None
    for index, (name, spec) in enumerate(raw.items()):
        cp = ("components", str(name))
        if not isinstance(spec, dict):
            check.add(cp, f"expected a mapping with fmu: ..., got {type(spec).__name__}")
            comps[name] = None
            continue
        spec = check.keys(spec, COMPONENT_KEYS, cp)
        if "." in str(name):
            check.add(cp, "expected a component name without '.'")
        elif not NAME.match(str(name)):
            check.add(cp, "expected a component name of letters, digits, '_' and '-', "
                      "starting with a letter or '_'")  # fmt: skip
        multiple = check.integer(spec, "multiple", cp, 1, minimum=1)
        fmu, description = _resolve_fmu(spec.get("fmu"), (*cp, "fmu"), models, check)
        if description is None:
            comps[name] = None
            continue
        variables = variables_of(name, description)
        values = _component_values(name, index, spec, variables, seed, check)
        ticks = experiment.ticks
        if multiple and ticks is not None and multiple > ticks:
            check.add(
                (*cp, "multiple"),
                f"expected at most the run's {ticks} steps, got {multiple}: the component "
                "would never step",
            )
        elif multiple and ticks is not None and ticks % multiple:
            check.warn(
                f"component {name}: stop is not a whole number of its steps "
                f"(multiple {multiple}); its last step is skipped"
            )
        comps[name] = Component(name, fmu, multiple or 1, values, variables, description)
    parts = [c for c in comps.values() if c is not None]
    _check_once_per_process(parts, check)
    return comps, parts


def _check_once_per_process(parts, check: Problems) -> None:
    """An FMU flagged ``canBeInstantiatedOnlyOncePerProcess`` may appear once in a system
    (the master runs every component in its own process)."""
    users: dict[str, list[str]] = {}
    for comp in parts:
        cs = comp.description.coSimulation
        if getattr(cs, "canBeInstantiatedOnlyOncePerProcess", False):
            users.setdefault(cs.modelIdentifier, []).append(comp.name)
    for identifier, names in users.items():
        for name in names[1:]:
            check.add(
                ("components", name, "fmu"),
                f"FMU {identifier} can be instantiated only once per process "
                f"(canBeInstantiatedOnlyOncePerProcess), and component {names[0]} uses it "
                "already",
            )


def _check_columns(name: str, section: Section, value, record, check: Problems) -> None:
    """The columns a section reads after the run must be recorded."""
    if section.columns is None or value is None or check.problems:
        return
    recorded = {v.full for v in record}
    missing = [c for c in section.columns(value) if c not in recorded]
    if missing:
        more = f" and {len(missing) - 6} more" if len(missing) > 6 else ""
        shown = ", ".join(missing[:6]) + more
        check.add(("record", "variables"), f"the {name} section reads {shown} after the run, "
                  f"which the record leaves out: record them (or remove the {name} section)")
        # fmt: skip


def check_system(
    data: dict,
    origins: Origins,
    source: str,
    models: Models | None = None,
    sections: Mapping[str, Section] | None = None,
) -> System:
    """Check the merged config ``data`` and resolve it into a :class:`System`."""
    models = models or {}
    sections = sections or {}
    check = Problems(origins.of, origins.display)
    check.keys(data, (*CORE_KEYS, *sections), ())
    experiment = _experiment(data, check)
    comps, parts = _components(data, experiment, models, check)
    parameters, comps = check_parameters(data, comps, check)
    parts = [comps[c.name] for c in parts]
    connections = check_connections(data.get("connections"), comps, check)
    # a step that gives no time grid is one problem: nothing else is measured in it
    grid_step = experiment.step if experiment.ticks is not None else None
    record, record_every = check_record(data.get("record"), comps, grid_step, check)
    events = check_events(data.get("events"), comps, connections, experiment, check)
    checked = {}
    for name, section in sections.items():
        if data.get(name) is not None:
            checked[name] = section.check(data[name], comps, check)
            _check_columns(name, section, checked[name], record, check)
    warn_unconnected(data.get("components"), parts, connections, check)
    check.raise_if_any()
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
        checked,
        parameters,
    )


def load(
    config,
    overrides=None,
    *,
    models: Models | None = None,
    sections: Mapping[str, Section] | None = None,
    **updates,
) -> System:
    """Load and check ``config`` (a YAML or ``.ssp`` path, or a dict) with ``overrides``
    (``--set`` strings or a dict of dotted keys) and keyword ``updates`` (``stop=5.0`` sets
    ``experiment.stop``). ``models`` and ``sections``: see the module docstring. Raises
    :class:`ConfigError` / :class:`ValidationError`."""
    origins = Origins()
    top_keys = (*CORE_KEYS, *(sections or {}))
    if isinstance(config, dict):
        source = "<dict>"
        check_tree(config, source)
        data = normalize(copy.deepcopy(config))
        merged: dict = {}
        for key in ("extends", "include"):
            parents = data.pop(key, None)
            for parent in parent_files(parents, source, key) if parents is not None else ():
                merged = merge(merged, load_file(Path(parent), origins), str(parent))
        absolute_fmus(data, Path.cwd())
        origins.mark(data, source)
        data = merge(merged, data, source)
    elif str(config).lower().endswith(".ssp"):  # an SSP archive
        from ..ssp.reader import read_ssp

        source = str(config)
        data = read_ssp(config)
        origins.mark(data, source)
    else:
        source = str(config)
        if source.lower().endswith(".fmu"):
            raise ConfigError(f"{source}: an FMU, expected a config (YAML) or an SSP; a config "
                              "names FMUs under components")  # fmt: skip
        data = load_file(Path(config), origins)
    data = resolve_connections(data, source)
    origins.note_connections(data)
    data = apply_overrides(data, overrides or [], origins, top_keys)
    exp_updates = {f"experiment.{k}": v for k, v in updates.items() if v is not None}
    if exp_updates:
        data = apply_overrides(data, exp_updates, origins, top_keys)
        for key in exp_updates:
            origins.files[tuple(key.split("."))] = "<argument>"
    return check_system(data, origins, source, models, sections)
