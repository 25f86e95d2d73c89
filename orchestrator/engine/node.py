"""The master's view of one component (a :class:`Node`): its slave, its schedule and its
preallocated batches; the one owner of that state.

Per FMI type a node has at most one batched set of its connected inputs, one batched get of
the outputs that feed others (``gets``: read after each of its steps) and one of the outputs
only recorded or only checked for NaN (``cold``: read on recorded ticks only,
:meth:`Node.read_cold`; between its steps a component's outputs do not change, so these are
the values an every-step read would have recorded). A connection is a *pull*: before the
target is set, its input slot is written from the source's output slot (times factor plus
offset). An Integer, Enumeration or Boolean set is made only when a value in it changed
since the last one (mode flags and counters that seldom change); Reals are always set.

The batches are added with :meth:`Node.add_get`, :meth:`Node.add_set` and
:meth:`Node.connect` (:mod:`orchestrator.engine.plan` does it for a system); what the
algorithms read on the hot path (``real_sum``, ``set_plan``) is derived here as they are
added. A manipulator overrides a connected input with :meth:`Node.detach` and gives it back
with :meth:`Node.attach` (which count in ``revision``: the compiled loop,
:mod:`orchestrator.engine.native`, then takes the node's pulls again).
"""

from __future__ import annotations

import math

from ..errors import OutputError
from ..fmi.types import TYPES


def summable(values, code: str = "d"):
    """``values`` (a ctypes array of doubles, or of floats with ``code`` "f") as a
    memoryview, whose ``sum`` is ten times faster than the array's; anything else (a list)
    as it is."""
    try:
        return memoryview(values).cast("B").cast(code)
    except TypeError:
        return values


def discrete(batch) -> bool:
    """An Integer, Enumeration or Boolean batch (of any width): set only what changed."""
    kind = getattr(batch, "kind", None)
    if kind is None:  # a batch of another kind of slave: its function names the type
        return batch.function.endswith(("Integer", "Boolean"))
    return TYPES[kind].family in ("Integer", "Enumeration", "Boolean")


class Node:
    """One component as the algorithms step it (see the module docstring).

    ``do_step(t, h) -> status`` is the slave's raw step; ``h`` the communication step of
    ``multiple`` base steps of ``step_size``. A fake slave for tests needs ``name``, ``fmi``
    (an :class:`orchestrator.fmi.versions.FmiVersion`) and ``check``
    (:class:`orchestrator.fmi.protocol.Instance` gives both)."""

    def __init__(self, name: str, slave, multiple: int, step_size: float, do_step):
        self.name = name
        self.slave = slave
        self.multiple = multiple
        self.h = multiple * step_size
        self.do_step = do_step
        self.step_function = slave.fmi.do_step  # named in a failed step's error
        self.sets: list = []
        self.set_plan: list[tuple] = []  # (batch, the values it last set, or None: always)
        self.gets: list = []
        self.real_get = None  # the hot Real get batch, checked for NaN/inf after each step
        self.real_names: list[str] = []
        self.real_sum = None  # its values, quick to sum
        self.cold: list = []  # gets read on recorded ticks only (see read_cold)
        self.cold_real = None  # the cold Real get batch, checked for NaN/inf there
        self.cold_real_names: list[str] = []
        # the other float gets checked for NaN/inf (FMI 3.0's Float32): (values to sum,
        # batch, names), hot (after each step) and cold (on recorded ticks)
        self.float_checks: list[tuple] = []
        self.cold_float_checks: list[tuple] = []
        self.fresh = True  # stepped since its cold gets were last read
        self.pulls: list[tuple] = []  # (target values, index, source values, index)
        self.scaled: list[tuple] = []  # the same with (..., factor, offset)
        self.revision = 0  # counts detach/attach (the compiled loop takes the pulls again)

    # -- building ----------------------------------------------------------------------------

    def add_get(self, batch, names: list[str], hot: bool = True, checked: bool = False) -> None:
        """A get of the variables ``names``: ``hot`` after every step, else on recorded
        ticks; ``checked``: a 64-bit float batch whose values must stay finite."""
        (self.gets if hot else self.cold).append(batch)
        if checked and getattr(batch, "kind", None) == "Float32":
            entry = (summable(batch.values, "f"), batch, list(names))
            (self.float_checks if hot else self.cold_float_checks).append(entry)
        elif checked and hot:
            self.real_get, self.real_names = batch, list(names)
            self.real_sum = summable(batch.values)
        elif checked:
            self.cold_real, self.cold_real_names = batch, list(names)

    def add_set(self, batch) -> None:
        """A set of connected inputs (made only on a change when :func:`discrete`)."""
        self.sets.append(batch)
        self.set_plan.append((batch, [] if discrete(batch) else None))

    def connect(self, target, i: int, source, j: int, factor=1.0, offset=0.0) -> None:
        """Pull ``source[j] * factor + offset`` into ``target[i]`` before each set."""
        if (factor, offset) == (1.0, 0.0):
            self.pulls.append((target, i, source, j))
        else:
            self.scaled.append((target, i, source, j, factor, offset))

    def detach(self, target, i: int) -> tuple[list, list]:
        """Stop pulling into ``target[i]``; returns what was pulled there (for attach)."""

        def feeds(pull):
            return pull[0] is target and pull[1] == i

        plain = [p for p in self.pulls if feeds(p)]
        scaled = [p for p in self.scaled if feeds(p)]
        self.pulls[:] = [p for p in self.pulls if not feeds(p)]
        self.scaled[:] = [p for p in self.scaled if not feeds(p)]
        self.revision += 1
        return plain, scaled

    def attach(self, detached: tuple[list, list]) -> None:
        """Pull again what :meth:`detach` returned."""
        self.pulls.extend(detached[0])
        self.scaled.extend(detached[1])
        self.revision += 1

    # -- reading -----------------------------------------------------------------------------

    def pull(self) -> None:
        """Write every connected input slot from its source's output slot."""
        for target, i, source, j in self.pulls:
            target[i] = source[j]
        for target, i, source, j, factor, offset in self.scaled:
            target[i] = source[j] * factor + offset

    def check_finite(self, time: float, batch=None, names=None, when: str = "") -> None:
        """Raise :class:`OutputError` naming the first NaN/infinite Real output (of the hot
        Real get, or of ``batch`` whose variables are ``names``); ``when``, e.g. "after
        initialization", is added to the message."""
        batch = self.real_get if batch is None else batch
        for name, value in zip(self.real_names if names is None else names, batch.values):
            if not math.isfinite(value):
                raise OutputError(self.name, name, value, time, when)

    def check_floats(self, time: float, checks=None, when: str = "") -> None:
        """:meth:`check_finite` of the other float gets (``checks``: the hot ones)."""
        for values, batch, names in self.float_checks if checks is None else checks:
            total = sum(values)
            if total - total != 0.0:
                self.check_finite(time, batch, names, when)

    def read_cold(self, time: float) -> None:
        """The cold gets, if the node stepped since they were last read, just before a row
        is recorded at ``time``."""
        if not self.fresh:  # its outputs are those read last time
            return
        self.fresh = False
        for batch in self.cold:
            status = batch.call()
            if status > 1:
                self.slave.check(batch.function, status, time)
        values = self.cold_real
        if values is not None:
            total = sum(values.values)
            if total - total != 0.0:  # NaN or infinity somewhere
                self.check_finite(time, values, self.cold_real_names)
        if self.cold_float_checks:
            self.check_floats(time, self.cold_float_checks)


def read_cold(nodes, time: float) -> None:
    """:meth:`Node.read_cold` of every node."""
    for node in nodes:
        if node.fresh:
            node.read_cold(time)
