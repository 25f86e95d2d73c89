"""Fixed-step master algorithms: Gauss-Seidel and Jacobi on an integer tick counter.

Time is the integer number ``k`` of base steps since the start; a component with step
multiple ``N`` steps at ticks ``k`` with ``k % N == 0`` over ``N`` base steps (libcosim's
decimation), and holds its outputs in between: after its step at tick ``k`` its outputs are
those at ``k + N`` and the others see them from tick ``k + 1`` on. A component whose last
step would end after the stop time is not stepped.

Each component is a :class:`orchestrator.engine.node.Node` (its batches, pulls and NaN
checks); an algorithm reads them and owns nothing of theirs.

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

An algorithm is a :class:`FixedStep` subclass with a ``name``, an :meth:`FixedStep.order`
of the components and a ``step(k)``; it is added in one place, :data:`ALGORITHMS` (the
config's ``experiment.algorithm`` is checked against it): ``ALGORITHMS[Mine.name] = Mine``.
"""

from __future__ import annotations

import math
from graphlib import CycleError, TopologicalSorter

from .node import Node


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


def schedule(nodes: list[Node], period: int) -> list[list[Node]]:
    """The nodes active at each tick modulo ``period`` (the lcm of the multiples)."""
    return [[n for n in nodes if k % n.multiple == 0] for k in range(period)]


class FixedStep:
    """Base class: ``step(k)`` advances every due node over tick ``k``; ``current`` is the
    node being stepped by ``step`` (:meth:`stepping`: by either loop; named when a step does
    not finish); ``runner``: the compiled loop running its ticks, if one does
    (:mod:`orchestrator.engine.native`)."""

    name = ""

    @staticmethod
    def order(names: list[str], edges: list[tuple[str, str]]) -> list[str]:
        """The order in which the components are given to the algorithm (declaration)."""
        return list(names)

    def __init__(self, nodes: list[Node], start: float, step_size: float, ticks: int):
        self.nodes = nodes
        self.start = start
        self.step_size = step_size
        self.ticks = ticks
        self.current: Node | None = None
        self.runner = None
        period = math.lcm(*[n.multiple for n in nodes]) if nodes else 1
        self.table = schedule(nodes, period) if period <= 100_000 else None
        self.period = period
        self.tail = ticks - max((n.multiple for n in nodes), default=1)

    def stepping(self) -> Node | None:
        """The node being stepped (or stepped last), by the compiled loop or by ``step``."""
        runner = self.runner
        node = None if runner is None else runner.current
        return self.current if node is None else node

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
                node.slave.check(batch.function, status, self.start + k * self.step_size)
        values = node.real_sum
        if values is not None:
            total = sum(values)
            if total - total != 0.0:  # NaN or infinity somewhere
                node.check_finite(self.start + (k + node.multiple) * self.step_size)
        if node.float_checks:  # FMI 3.0's Float32 outputs
            node.check_floats(self.start + (k + node.multiple) * self.step_size)

    def _set_and_step(self, node: Node, t: float) -> None:
        self.current = node
        for target, i, source, j in node.pulls:  # node.pull(), inline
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
                node.slave.check(batch.function, status, t)
        status = node.do_step(t, node.h)
        node.fresh = True
        if status > 1:
            node.slave.check(node.step_function, status, t)


class GaussSeidel(FixedStep):
    name = "gauss-seidel"

    @staticmethod
    def order(names: list[str], edges: list[tuple[str, str]]) -> list[str]:
        """Sources first (:func:`gauss_seidel_order`)."""
        return gauss_seidel_order(names, edges)[0]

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
            self.current = node
            self._get(node, k)


#: The algorithms by name: the one registry (``experiment.algorithm`` is one of its keys).
ALGORITHMS = {GaussSeidel.name: GaussSeidel, Jacobi.name: Jacobi}
