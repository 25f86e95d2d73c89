"""Fixed-step master algorithms: Gauss-Seidel and Jacobi on an integer tick counter.

Time is the integer number ``k`` of base steps since the start; a component with step
multiple ``N`` steps at ticks ``k`` with ``k % N == 0`` over ``N`` base steps (libcosim's
decimation), and holds its outputs in between: after its step at tick ``k`` its outputs are
those at ``k + N`` and the others see them from tick ``k + 1`` on. A component whose last
step would end after the stop time is not stepped.

Each component (a :class:`Node`) has, per FMI type, one preallocated batched set of its
connected inputs, one batched get of the outputs that feed others (read after each of its
steps) and one of the outputs that are only recorded or only checked for NaN (``cold``: read
on recorded ticks only, :func:`read_cold`; between its steps a component's outputs do not
change, so these are the values an every-step read would have recorded). A connection is a
"pull": before the target is set, its input slot is written from the source's output slot
(times factor plus offset). An Integer or Boolean set is made only when a value in it changed
since the last one (these are mode flags and counters that seldom change); Reals are always
set.

* **Gauss-Seidel** (default): components are stepped one after the other in the order of the
  connection graph (sources first, :func:`gauss_seidel_order`), each taking the outputs its
  sources computed in this very step. An open chain A -> B -> C has no delay. In a feedback
  loop the cycle is broken at the component of the cycle declared first in the config: its
  inputs from the cycle are taken from the previous step (one base step of delay there only).
  Declare the plant first in a plant-controller loop.
* **Jacobi**: every component is set from the outputs of the previous step, all are stepped,
  then all outputs are read: every connection has one step of delay (the end of a chain of n
  components lags its start by n - 1 steps), but the steps are independent of each other.

Both cost the same per step: at most one set, one step and one get per component and FMI
type (``benchmarks/count_calls.py`` counts them).
"""

from __future__ import annotations

import math
from graphlib import CycleError, TopologicalSorter

from ..errors import OutputError
from ..fmi.slave import check
from ..fmi.types import TYPES


class Node:
    """The master's view of one component: its slave, schedule and preallocated batches.

    ``sets``/``gets`` are lists of :class:`orchestrator.fmi.slave.Batch` (one per FMI type used),
    ``pulls`` the connections into this node as ``(target_values, target_index,
    source_values, source_index)`` and ``scaled`` those with a factor or offset as
    ``(..., factor, offset)``. A fake slave for tests only needs ``name`` and these.
    """

    def __init__(self, name, slave, multiple, step_size, do_step):
        self.name = name
        self.slave = slave
        self.multiple = multiple
        self.h = multiple * step_size
        self.do_step = do_step  # (t, h) -> status
        self.sets: list = []
        self.gets: list = []
        self.real_get = None  # the Real get batch, checked for NaN/inf
        self.real_names: list[str] = []
        self.cold: list = []  # gets read on recorded ticks only (see read_cold)
        self.cold_real = None  # the cold Real get batch, checked for NaN/inf there
        self.cold_real_names: list[str] = []
        self.fresh = True  # stepped since its cold gets were last read
        self.real_sum = None  # the Real get's values, quick to sum (set by FixedStep)
        self.pulls: list[tuple] = []
        self.scaled: list[tuple] = []


def gauss_seidel_order(names: list[str], edges: list[tuple[str, str]]):
    """``(order, delayed)``: a topological order of ``names`` over ``edges`` (source, target),
    with every cycle broken at its member declared first in ``names`` (the edges from the
    cycle into it are ``delayed``: they carry the previous step's value)."""
    position = {n: i for i, n in enumerate(names)}
    live = set(edges)
    delayed: set[tuple[str, str]] = set()
    while True:
        graph = {n: set() for n in names}
        for src, dst in live:
            if src != dst:
                graph[dst].add(src)
        try:
            order = list(TopologicalSorter(graph).static_order())
            break
        except CycleError as error:
            cycle = set(error.args[1])
            first = min(cycle, key=position.__getitem__)
            cut = {(s, d) for s, d in live if d == first and s in cycle}
            live -= cut
            delayed |= cut
    # static_order is deterministic but not declaration-stable: sort ties by declaration.
    rank = {}
    for n in order:
        rank[n] = max([rank[s] + 1 for s in graph[n]], default=0)
    order.sort(key=lambda n: (rank[n], position[n]))
    delayed |= {(s, d) for s, d in live if s == d}
    return order, delayed


def summable(values):
    """``values`` (a ctypes array of doubles) as a memoryview, whose ``sum`` is ten times
    faster than the array's; anything else (a list) as it is."""
    try:
        return memoryview(values).cast("B").cast("d")
    except TypeError:
        return values


def check_finite(node: Node, time: float, batch=None, names=None, when: str = "") -> None:
    """Raise :class:`OutputError` naming the first NaN/infinite Real output of ``node`` (in
    its Real get, or in ``batch`` whose variables are ``names``); ``when``, e.g. "after
    initialization", is added to the message."""
    batch = node.real_get if batch is None else batch
    for name, value in zip(node.real_names if names is None else names, batch.values):
        if not math.isfinite(value):
            raise OutputError(node.name, name, value, time, when)


def read_cold(nodes, time: float) -> None:
    """The cold gets of every node that stepped since they were last read (the outputs only
    recorded or only checked for NaN), just before a row is recorded at ``time``."""
    for node in nodes:
        if not node.fresh:  # its outputs are those read last time
            continue
        node.fresh = False
        for batch in node.cold:
            status = batch.call()
            if status > 1:
                check(node.slave, batch.function, status, time)
        values = node.cold_real
        if values is not None:
            total = sum(values.values)
            if total - total != 0.0:  # NaN or infinity somewhere
                check_finite(node, time, values, node.cold_real_names)


def pull(node: Node) -> None:
    """Write every connected input slot of ``node`` from its source's output slot."""
    for target, i, source, j in node.pulls:
        target[i] = source[j]
    for target, i, source, j, factor, offset in node.scaled:
        target[i] = source[j] * factor + offset


def schedule(nodes: list[Node], period: int) -> list[list[Node]]:
    """The nodes active at each tick modulo ``period`` (the lcm of the multiples)."""
    return [[n for n in nodes if k % n.multiple == 0] for k in range(period)]


def _discrete(batch) -> bool:
    """An Integer, Enumeration or Boolean batch (of any width): set only what changed."""
    kind = getattr(batch, "kind", None)
    if kind is None:  # a batch of another kind of slave: its function names the type
        return batch.function.endswith(("Integer", "Boolean"))
    return TYPES[kind].family in ("Integer", "Enumeration", "Boolean")


class FixedStep:
    """Base class: ``step(k)`` advances every due node over tick ``k``."""

    name = ""

    def __init__(self, nodes: list[Node], start: float, step_size: float, ticks: int):
        self.nodes = nodes
        self.start = start
        self.step_size = step_size
        self.ticks = ticks
        period = math.lcm(*[n.multiple for n in nodes]) if nodes else 1
        self.table = schedule(nodes, period) if period <= 100_000 else None
        self.period = period
        self.tail = ticks - max((n.multiple for n in nodes), default=1)
        for node in nodes:
            node.real_sum = None if node.real_get is None else summable(node.real_get.values)
        for node in nodes:  # (batch, the values it last set or None: always set)
            node.set_plan = [(b, [] if _discrete(b) else None) for b in node.sets]

    def active(self, k: int) -> list[Node]:
        table = self.table
        nodes = (
            table[k % self.period]
            if table is not None
            else [n for n in self.nodes if k % n.multiple == 0]
        )
        if k > self.tail:  # near the end: no step may end after the stop time
            nodes = [n for n in nodes if k + n.multiple <= self.ticks]
        return nodes

    def _get(self, node: Node, k: int) -> None:
        for batch in node.gets:
            status = batch.call()
            if status > 1:
                check(node.slave, batch.function, status, self.start + k * self.step_size)
        values = node.real_sum
        if values is not None:
            total = sum(values)
            if total - total != 0.0:  # NaN or infinity somewhere
                check_finite(node, self.start + (k + node.multiple) * self.step_size)

    def _set_and_step(self, node: Node, t: float) -> None:
        for target, i, source, j in node.pulls:  # pull(node), inline
            target[i] = source[j]
        for target, i, source, j, factor, offset in node.scaled:
            target[i] = source[j] * factor + offset
        for batch, last in node.set_plan:
            if last is not None:  # Integer/Boolean: set only what changed
                now = batch.values[:]
                if now == last:
                    continue
                last[:] = now
            status = batch.call()
            if status > 1:
                check(node.slave, batch.function, status, t)
        status = node.do_step(t, node.h)
        node.fresh = True
        if status > 1:
            check(node.slave, f"{getattr(node.slave, 'prefix', 'fmi2')}DoStep", status, t)


class GaussSeidel(FixedStep):
    name = "gauss-seidel"

    def step(self, k: int) -> None:
        t = self.start + k * self.step_size
        for node in self.active(k):
            self._set_and_step(node, t)
            self._get(node, k)


class Jacobi(FixedStep):
    name = "jacobi"

    def step(self, k: int) -> None:
        t = self.start + k * self.step_size
        nodes = self.active(k)
        for node in nodes:  # every pull reads the previous step's outputs
            self._set_and_step(node, t)
        for node in nodes:
            self._get(node, k)


ALGORITHMS = {GaussSeidel.name: GaussSeidel, Jacobi.name: Jacobi}
