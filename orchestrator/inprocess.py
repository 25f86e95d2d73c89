"""Run a config in one process without FMI: the pure model classes in a plain loop.

The same system (``orchestrator.config.load``), the same Gauss-Seidel order and loop breaking
(``algorithm.gauss_seidel_order``), the same multi-rate schedule and the same recording as the
FMI master, but every component is the pure model class of this project's FMU (``fmus.MODELS``)
and a connection is an attribute copy. It serves two purposes:

* the speed floor of the co-simulation (``benchmarks/bench_mission.py`` reports the ratio
  co-simulation / in-process), and
* a second method for the master: with the same inputs the two give the same numbers to the
  last bit (the FMUs run the same code, and values cross FMI as C doubles).

Only this project's FMUs can run here; Jacobi and events are not supported (a clear error).
"""

from __future__ import annotations

import importlib
import time

import numpy as np

from . import config as config_module
from .algorithm import gauss_seidel_order
from .errors import ConfigError, SimulationError

_DTYPES = {"Real": np.float64, "Integer": np.int64, "Boolean": np.bool_}


def _model_class(component):
    from fmus import MODELS

    name = component.description.modelName
    if name not in MODELS:
        raise ConfigError(
            f"component {component.name}: {name} is not one of this project's FMUs "
            f"({', '.join(sorted(MODELS))}): the in-process runner needs its pure model"
        )
    module, cls = MODELS[name].split(":")
    return getattr(importlib.import_module(f"fmus.{module}"), cls)


def run_inprocess(config, set=None, **overrides) -> np.ndarray:
    """Load ``config`` like :func:`orchestrator.run.run` and run it without FMI."""
    return simulate_inprocess(config_module.load(config, set, **overrides))


def simulate_inprocess(system, timing: dict | None = None) -> np.ndarray:
    """Run a loaded system without FMI; ``timing["loop"]`` gets the loop's wall time [s]."""
    exp = system.experiment
    if exp.algorithm != "gauss-seidel":
        raise ConfigError("the in-process runner implements gauss-seidel only")
    if system.events:
        raise ConfigError("the in-process runner does not apply events")
    names = [c.name for c in system.components]
    models = {}
    for comp in system.components:
        model = _model_class(comp)()
        for name, value in comp.values:
            model.set(name, value)
        models[comp.name] = model
    edges = sorted({(c.source.component, c.target.component) for c in system.connections})
    order, _delayed = gauss_seidel_order(names, edges)
    # per target component: (target model, [(input name, source model, output name, a, b)])
    feeds = {name: [] for name in names}
    for conn in system.connections:
        feeds[conn.target.component].append(
            (
                conn.target.name,
                models[conn.source.component],
                conn.source.name,
                conn.factor,
                conn.offset,
                conn.target.type,
            )
        )
    steps = [(models[n], feeds[n], system.component(n).multiple) for n in order]

    def pull(model, feed):
        values = model.__dict__
        for target, source, output, factor, offset, kind in feed:
            value = getattr(source, output)
            if factor != 1.0 or offset != 0.0:
                value = value * factor + offset
            values[target] = (
                value if kind == "Real" else (int(value) if kind == "Integer" else bool(value))
            )

    # initialization, as the master does it: connected start values flow (in initialization
    # mode an FMU's outputs are still its start values), then every model initializes
    for model, feed, _multiple in steps:
        pull(model, feed)
    for comp in system.components:
        models[comp.name].initialize()

    columns = [(v.full, models[v.component], v.name) for v in system.record]
    every = system.record_every
    rows = exp.ticks // every + 1
    result = np.zeros(
        rows,
        dtype=[("time", np.float64)]
        + [(full, _DTYPES[v.type]) for (full, _, _), v in zip(columns, system.record)],
    )
    getters = [(full, model.__dict__, name) for full, model, name in columns]

    def record(row, tick):
        result["time"][row] = exp.start + tick * exp.step
        line = result[row]
        for full, values, name in getters:
            line[full] = values[name]

    record(0, 0)
    started = time.perf_counter()
    for k in range(exp.ticks):
        t = exp.start + k * exp.step
        for model, feed, multiple in steps:
            if k % multiple or k + multiple > exp.ticks:
                continue
            pull(model, feed)
            try:
                model.check_inputs_finite()
                model.step(t, multiple * exp.step)
            except Exception as error:
                raise SimulationError(f"{type(model).__name__}: {error}", t) from None
        if (k + 1) % every == 0:
            record((k + 1) // every, k + 1)
    if timing is not None:
        timing["loop"] = time.perf_counter() - started
    return result
