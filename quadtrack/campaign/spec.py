"""The campaign file -> a checked :class:`Campaign`, and what run ``i`` of it is.

A campaign file (YAML, schema in ``docs/campaigns.md``) names a base config, the number of
runs, the campaign seed and what varies: random draws around a parameter (``vary``), a
cartesian grid (``grid``) and the run seeds (``seeds``). :func:`load_campaign` reports every
problem at once, one line each, ``<file>: <key>: <what was expected>``
(:class:`orchestrator.problems.Problems`).

Run ``i`` is fully described by a list of ``--set`` overrides derived from ``(campaign seed,
i)`` only (:meth:`Campaign.run_spec`):

* its generator is ``numpy.random.default_rng([campaign_seed, i])``; from it the run seed
  (``experiment.seed``, with ``seeds: random``) is drawn first, then the ``vary`` entries in
  the order of the file;
* its grid point is ``i % n_grid`` (the first grid key varies slowest);
* drawn Reals are rounded to 6 significant digits (:mod:`quadtrack.campaign.draws`), so
  that the printed override *is* the value that ran: ``quadtrack run BASE --set ...`` (the
  ``command`` column) reproduces the run and its metrics exactly (:func:`format_value` writes
  text that reads back as the same value).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import shlex
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from orchestrator.config.loader import Origins, load_file
from orchestrator.config.yaml_text import parse_value, read_yaml
from orchestrator.engine.run_record import portable_path
from orchestrator.errors import ConfigError, ValidationError
from orchestrator.fmi.types import TYPES, start_value
from orchestrator.problems import Problems, close

from ..mission.metrics import METRICS
from .draws import DISTRIBUTIONS, Draw, check_draw

CAMPAIGN_KEYS = (
    "base", "runs", "seed", "seeds", "set", "vary", "grid", "success", "save_runs", "in_process",
)  # fmt: skip
SEED_MODES = ("random", "base")
SEED_LIMIT = 2**31 - 1  # experiment.seed + component index must fit an FMI Integer
DEFAULT_SUCCESS = {
    "horizontal_error_rms_settled": {"max": 0.15},
    "in_view_share_settled": {"min": 0.99},
}
STATUSES = ("ok", "failed", "invalid", "crashed")
# Columns of the table that describe the execution, not the run (differ between executions).
EXECUTION_COLUMNS = ("wall_time", "worker", "in_process")

__all__ = [
    "CAMPAIGN_KEYS", "DEFAULT_SUCCESS", "DISTRIBUTIONS", "EXECUTION_COLUMNS", "SEED_LIMIT",
    "SEED_MODES", "STATUSES", "Campaign", "Draw", "format_value", "load_campaign",
]  # fmt: skip


@dataclass
class Campaign:
    """A checked campaign spec (see :func:`load_campaign`)."""

    source: str  # the campaign file
    name: str
    base: Path  # the base config
    base_data: dict  # the base config merged (extends resolved), as data
    runs: int
    seed: int
    seeds: str
    fixed: dict  # dotted key -> value, applied to every run
    draws: list[Draw]
    grid: dict  # dotted key -> list of values
    success: dict  # metric -> {min|max: bound}
    save_runs: bool = False
    in_process: bool = False  # the project's models run as in-process slaves (no FMI)
    mission: dict = field(default_factory=dict)
    fingerprint: str = ""  # sha256 of the merged base config and of every FMU file

    @property
    def grid_points(self) -> list[dict]:
        keys = list(self.grid)
        return [dict(zip(keys, combo)) for combo in itertools.product(*self.grid.values())]

    @property
    def varied(self) -> list[str]:
        """The varied keys (table columns), ``experiment.seed`` first if drawn."""
        keys = ["experiment.seed"] if self.seeds == "random" else []
        return keys + [d.key for d in self.draws] + [k for k in self.grid if k not in keys]

    def run_spec(self, index: int) -> dict:
        """Run ``index``: its parameters (varied keys -> values), seed and ``--set`` list."""
        rng = np.random.default_rng([self.seed, index])
        params: dict[str, Any] = {}
        if self.seeds == "random":
            params["experiment.seed"] = int(rng.integers(0, SEED_LIMIT - 1000))
        for draw in self.draws:
            params[draw.key] = draw.sample(rng)
        points = self.grid_points
        if self.grid:
            params.update(points[index % len(points)])
        overrides = {**self.fixed, **params}
        seed = overrides.get("experiment.seed", self.base_data.get("experiment", {}).get("seed", 0))
        sets = [f"{key}={format_value(value)}" for key, value in overrides.items()]
        return {"index": index, "seed": seed, "params": params, "set": sets}

    def command(self, sets: list[str]) -> str:
        """The ``quadtrack run BASE --set ...`` command line of a run's ``--set`` list."""
        base = self.base
        try:
            base = base.relative_to(Path.cwd())
        except ValueError:
            pass
        words = ["quadtrack", "run", str(base)]
        for item in sets:
            words += ["--set", item]
        return shlex.join(words)


def format_value(value) -> str:
    """``--set`` text of ``value`` that reads back (YAML) as exactly ``value``."""
    if isinstance(value, bool):
        text = "true" if value else "false"
    elif isinstance(value, float):
        text = repr(value)
        mantissa, sep, exponent = text.partition("e")
        if sep and "." not in mantissa:
            text = f"{mantissa}.0e{exponent}"  # YAML 1.1 needs a dot in 1.0e-05
    elif isinstance(value, int):
        text = str(value)
    else:
        text = json.dumps(value) if not isinstance(value, str) else value
    if parse_value(text) != value:
        raise ConfigError(f"value {value!r} does not read back from --set text {text!r}")
    return text


def command_line_sets(sets, stop: float | None) -> dict:
    """``{dotted key: value}`` of ``--set`` texts and ``--stop`` (``experiment.stop``)."""
    fixed = {}
    for text in sets:
        key, sep, value = str(text).partition("=")
        if not sep or "." not in key:
            raise ConfigError(f"--set {text}: expected comp.var=value")
        fixed[key.strip()] = parse_value(value.strip())
    if stop is not None:
        fixed["experiment.stop"] = stop
    return fixed


def _base_value(system, key: str):
    """``(value, is_integer, problem)`` of ``key`` in the loaded base system; ``problem`` is
    the text of what is wrong with ``key``, or None."""
    head, _, name = key.partition(".")
    if head == "experiment":
        if not hasattr(system.experiment, name) or name == "ticks":
            return None, False, f"unknown experiment key{close(name, ('start', 'stop', 'step'))}"
        value = getattr(system.experiment, name)
        return value, isinstance(value, int) and not isinstance(value, bool), None
    if head == "parameters":  # a system parameter (docs/config.md)
        known = {p.name: p for p in system.parameters}
        if name not in known:
            return None, False, f"unknown system parameter {name!r}{close(name, known)}"
        return known[name].value, TYPES[known[name].type].family == "Integer", None
    names = [c.name for c in system.components]
    if head not in names:
        return None, False, f"unknown component {head!r}{close(head, names)}"
    comp = system.component(head)
    var = comp.variables.get(name)
    if var is None:
        return (
            None,
            False,
            f"component {head} has no variable {name!r}{close(name, comp.variables)}",
        )
    if var.causality not in ("parameter", "input"):
        return None, False, f"expected a parameter or an input, {key} is an {var.causality}"
    if var.type not in TYPES or not TYPES[var.type].supported:  # a Binary, a Clock
        return None, False, f"expected a variable a value can be drawn for, {key} is a {var.type}"
    values = dict(comp.values)
    if name in values:
        value = values[name]
    else:
        described = next(v for v in comp.description.modelVariables if v.name == name)
        value = start_value(described, var.type)
    return value, var.type == "Integer", None


def load_campaign(path, sets=(), stop: float | None = None) -> Campaign:
    """Read and check a campaign file; raise :class:`ValidationError` (one line per problem:
    ``<file>: <key>: <what was expected>``) or :class:`ConfigError`. ``sets`` (``--set``
    texts ``comp.var=value``) and ``stop`` (``--stop``) are added to the file's ``set:``
    (over what it says of the same key), as ``quadtrack run`` adds them to a config."""
    from ..project import load

    path = Path(path)
    raw = read_yaml(path, "a campaign (base, runs, vary, grid, success, ...)")
    source = str(path)
    problems = Problems(source)
    problems.keys(raw, CAMPAIGN_KEYS, ())
    base_name = raw.get("base")
    if not isinstance(base_name, str):
        problems.add("base", f"expected the path of a config file (required), got {base_name!r}")
        problems.raise_if_any()
    base = (path.parent / base_name).resolve()
    if not base.is_file():
        why = "is not a regular file" if base.exists() else "does not exist"
        problems.add("base", f"expected a readable config file, {portable_path(base)} {why}")
    seed = problems.integer(raw, "seed", (), default=0, minimum=0)
    seeds = raw.get("seeds", "random")
    if seeds not in SEED_MODES:
        problems.add("seeds", f"expected one of {', '.join(SEED_MODES)}, got {seeds!r}")
    fixed = raw.get("set") or {}
    if not isinstance(fixed, dict):
        problems.add("set", f"expected a mapping of comp.var to values, got {fixed!r}")
        fixed = {}
    file_set = {str(k): v for k, v in fixed.items()}  # the campaign file's own set:
    fixed = {**fixed, **command_line_sets(sets, stop)}
    vary = raw.get("vary") or {}
    if not isinstance(vary, dict):
        problems.add("vary", f"expected a mapping of comp.var to draws, got {vary!r}")
        vary = {}
    grid = raw.get("grid") or {}
    if not isinstance(grid, dict):
        problems.add("grid", f"expected a mapping of comp.var to lists of values, got {grid!r}")
        grid = {}
    for key, values in grid.items():
        if not isinstance(values, list) or not values:
            problems.add(("grid", key), f"expected a non-empty list of values, got {values!r}")
        if key in vary:
            problems.add(("grid", key), "expected a key not also under vary")
    if seeds == "random":
        for section, keys in (("vary", vary), ("grid", grid)):
            if "experiment.seed" in keys:
                problems.add((section, "experiment.seed"), "expected seeds: base to vary the seed")
    n_grid = math.prod(len(v) for v in grid.values() if isinstance(v, list)) if grid else 1
    runs = problems.integer(raw, "runs", (), default=n_grid, minimum=1)
    if runs is not None and grid and runs < n_grid:
        problems.add("runs", f"expected at least the {n_grid} grid points, got {runs}")
    success = raw.get("success", DEFAULT_SUCCESS)
    if not isinstance(success, dict):
        problems.add("success", f"expected a mapping metric -> {{min|max: bound}}, got {success!r}")
        success = {}
    for metric, bound in success.items():
        if metric not in METRICS or metric == "phases":
            problems.add(("success", str(metric)), f"unknown metric{close(metric, METRICS)} "
                         "(docs/campaigns.md lists them)")  # fmt: skip
            continue
        if not isinstance(bound, dict) or not bound or set(bound) - {"min", "max"}:
            problems.add(
                ("success", metric), f"expected {{min: x}} and/or {{max: y}}, got {bound!r}"
            )
            continue
        limits = {name: problems.number(bound, name, ("success", metric)) for name in bound}
        if None not in limits.values() and limits.get("min", -math.inf) > limits.get("max",
                                                                                    math.inf):
            problems.add(("success", metric), f"expected min <= max (no run could succeed), "
                         f"got min {limits['min']:g} > max {limits['max']:g}")  # fmt: skip
    save_runs = problems.boolean(raw, "save_runs", (), default=False)
    in_process = problems.boolean(raw, "in_process", (), default=False)
    problems.raise_if_any()

    # The base with the fixed overrides: its values are what ``relative`` draws are around.
    base_data = load_file(base, Origins())
    try:
        system = load(base, {str(k): v for k, v in fixed.items()})
    except ValidationError as error:
        # a problem of the file's own set is named by its file; else the command line's --set
        try:
            load(base, file_set)
        except ValidationError as own:
            raise ValidationError([f"{source}: set: {p}" for p in own.problems]) from None
        raise ValidationError(error.problems) from None
    draws = []
    for key, entry in vary.items():
        key = str(key)
        if "." not in key:
            problems.add(("vary", key), "expected comp.var, experiment.key or parameters.name")
            continue
        draw = check_draw(problems, key, entry)
        value, integer, problem = _base_value(system, key)
        if problem:
            problems.add(("vary", key), problem)
            continue
        if draw is None:
            continue
        draw.base, draw.integer = value, integer
        needs_base = draw.relative is not None or draw.plus_minus is not None
        needs_base = needs_base or (draw.dist == "normal" and draw.mean is None)
        if needs_base and (isinstance(value, bool) or not isinstance(value, int | float)):
            problems.add(
                ("vary", key), f"expected a numeric base value to draw around, got {value!r}"
            )
            continue
        draws.append(draw)
    for key in grid:
        if "." not in str(key):
            problems.add(("grid", key), "expected comp.var, experiment.key or parameters.name")
            continue
        _value, _integer, problem = _base_value(system, str(key))
        if problem:
            problems.add(("grid", key), problem)
    mission = system.sections.get("mission")
    if mission is None:  # every run's metrics would fail on the missing columns
        problems.add("base", f"expected a config with a mission: section (the campaign's "
                     f"metrics come from it), {portable_path(base)} has none")  # fmt: skip
    problems.raise_if_any()
    from orchestrator.fmi.archive import file_hash

    digest = hashlib.sha256(json.dumps(base_data, sort_keys=True, default=str).encode())
    for comp in system.components:
        digest.update(file_hash(comp.fmu).encode())
    return Campaign(
        source=source,
        name=path.stem,
        base=base,
        base_data=base_data,
        runs=runs,
        seed=seed,
        seeds=seeds,
        fixed={str(k): v for k, v in fixed.items()},
        draws=draws,
        grid={str(k): v for k, v in grid.items()},
        success=success,
        save_runs=save_runs,
        in_process=bool(in_process),
        mission=mission.as_dict(),
        fingerprint=digest.hexdigest(),
    )
