"""Run one FMU alone at a fixed step: the unit-test bench for a single component.

Like ``fmpy.simulate_fmu`` but with a fixed communication step always (no step picked for
you), a failed step raised as an error instead of silently ending the run, and the library
kept loaded (see ``orchestrator.fmi.slave``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np

from .engine import signals
from .errors import SlaveError
from .fmi.slave import open_slave
from .fmi.types import TYPES


def simulate_single(
    fmu: str | Path,
    stop_time: float,
    step: float = 1e-3,
    start_values: Mapping | None = None,
    inputs: Mapping | Callable[[float], Mapping] | None = None,
    outputs: list[str] | None = None,
    start_time: float = 0.0,
    name: str = "fmu",
    environment: Mapping[str, str] | None = None,
) -> np.ndarray:
    """Simulate ``fmu`` from ``start_time`` to ``stop_time`` with a fixed ``step``.

    ``inputs`` is either a constant mapping (name -> value) or a function of time returning
    one, evaluated at the start of every step. The result is a structured array with
    ``time`` and one column per name of ``outputs`` (default: every output), recorded at
    the start time and after every step. ``environment``: variables set while the FMU is
    instantiated. Raises :class:`orchestrator.errors.SlaveError` (also for a terminate or a
    free, ``fmi2Terminate``/``fmi3Terminate`` ..., that does not return within
    ``orchestrator.engine.signals.CLEANUP_TIMEOUT`` seconds: the instance is abandoned).
    """
    slave = open_slave(name, fmu, environment=environment)
    if outputs is None:
        outputs = [v.name for v in slave.description.modelVariables if v.causality == "output"]
    n = int(round((stop_time - start_time) / step))
    dtype = [("time", np.float64)] + [(o, TYPES[slave.variables[o].type].dtype) for o in outputs]
    result = np.zeros(n + 1, dtype=dtype)
    input_of = inputs if callable(inputs) else (lambda t, c=dict(inputs or {}): c)
    slave.instantiate()
    try:
        slave.setup(start_time, stop_time)
        slave.enter_initialization()
        slave.set_values(dict(start_values or {}))
        slave.set_values(dict(input_of(start_time)))
        slave.exit_initialization()
        row = slave.get_values(outputs)
        result[0] = (start_time, *[row[o] for o in outputs])
        for k in range(n):
            t = start_time + k * step
            values = input_of(t)
            if values:
                slave.set_values(dict(values))
            slave.do_step(t, step)
            row = slave.get_values(outputs)
            result[k + 1] = (start_time + (k + 1) * step, *[row[o] for o in outputs])
    finally:  # each call for at most CLEANUP_TIMEOUT s; a hung instance is abandoned
        fmi = slave.fmi
        calls = [(name, fmi.terminate, slave.terminate), (name, fmi.free, slave.free)]
        try:
            signals.bounded_cleanup(calls, signals.CLEANUP_TIMEOUT)
        except signals.Abandoned as stuck:
            raise SlaveError(
                name, stuck.function, None, f"did not return within {stuck.limit:g} s: abandoned"
            ) from None
    return result
