"""Initialization: the experiment set up, the parameters and start values set, and the
connected values propagated in initialization mode to a fixed point.

Every round gets every source (the hot gets), pulls every connection and sets every target,
until no target changes (Reals within ``init_tolerance`` relative: ``|new - old| <= tol (1 +
|old|)``), at most ``init_iterations`` rounds, else :class:`InitializationError` naming the
inputs that still change. Then initialization mode is left and the outputs are read once more
(a NaN there is named "after initialization").
"""

from __future__ import annotations

import math

from ..errors import InitializationError
from ..structure import System


def _checked(call, node, batch, time: float) -> None:
    """A batched get or set of ``node`` under the watchdog, its status checked."""
    node.slave.check(batch.function, call(node.slave, batch.function, batch.call), time)


def initialize(system: System, slaves, nodes: dict, plan, call, info: dict) -> None:
    """Initialize ``slaves`` (in component order) and their ``nodes``; ``call(slave,
    function, f, *args)`` runs each FMI call (under the watchdog). ``info``, the run's, gets
    ``init_iterations`` once the values settled and ``initialization_log`` (what each FMU
    logged at status OK while initializing, e.g. how a model's numerics run) once
    initialization mode is left."""
    exp = system.experiment
    for comp, slave in zip(system.components, slaves):
        if slave.fmi.setup is not None:
            call(slave, slave.fmi.setup, slave.setup, exp.start, exp.stop_time)
        else:  # FMI 3.0: the times go with the entry into initialization mode
            slave.setup(exp.start, exp.stop_time)
        call(slave, slave.fmi.set_any, slave.set_values, dict(comp.values))
    for slave in slaves:
        call(slave, slave.fmi.enter_initialization, slave.enter_initialization)
    nodes = list(nodes.values())
    previous = None
    for _round in range(exp.init_iterations + 1):
        for node in nodes:
            for batch in node.gets:
                _checked(call, node, batch, exp.start)
        for node in nodes:
            node.pull()
        current = {name: values[i] for name, (values, i) in plan.inputs.items()}
        if previous is not None:
            # (input, before, after) of the inputs still changing in this round
            moving = [(f, previous[f], v) for f, v in current.items()
                      if not _same(previous[f], v, exp)]  # fmt: skip
            if not moving:
                break
        for node in nodes:
            for batch in node.sets:
                _checked(call, node, batch, exp.start)
        previous = current
    else:
        detail = ", ".join(_change(*change) for change in moving[:3])
        raise InitializationError(
            f"initialization did not converge in {exp.init_iterations} iterations "
            f"(experiment.init_iterations): still changing: {detail}",
            exp.start,
        )
    info["init_iterations"] = _round
    for node in nodes:  # the outputs only recorded, read once in initialization mode too
        for batch in node.cold:
            _checked(call, node, batch, exp.start)
    plan.initial_read = True
    for slave in slaves:
        call(slave, slave.fmi.exit_initialization, slave.exit_initialization)
    info["initialization_log"] = {
        s.name: [m for status, m in s.messages if status == 0] for s in slaves
    }
    for node in nodes:
        for batch in node.gets:
            _checked(call, node, batch, exp.start)
        if node.real_get is not None:  # a NaN from initialization is named as such
            node.check_finite(exp.start, when="after initialization")
        node.check_floats(exp.start, when="after initialization")


def _change(name: str, old, new) -> str:
    """``name (old -> new, by delta)``: what still changes after the last round."""
    if isinstance(old, float) and isinstance(new, float):
        if not (math.isfinite(old) and math.isfinite(new)):
            return f"{name} ({old!r} -> {new!r}: diverging)"
        return f"{name} ({old!r} -> {new!r}, by {new - old:.3g})"
    return f"{name} ({old!r} -> {new!r})"


def _same(old, new, exp) -> bool:
    if isinstance(old, float):
        return abs(new - old) <= exp.init_tolerance * (1.0 + abs(old)) or old == new
    return old == new
