"""What the execution shows its observers and manipulators: a :class:`RunView`.

Variables are named ``component.variable``. A reader is a preallocated batched get (one per
component and FMI type) that returns the current values when called: an observer makes it
once in ``setup`` and calls it when notified. :meth:`RunView.set` sets an unconnected input or
a tunable parameter at once (one batched set per type); :meth:`RunView.override` holds a
connected input at a value (its connection detached until :meth:`RunView.release`).
"""

from __future__ import annotations

from ..structure import System
from .node import Node, read_cold
from .plan import Plan


class RunView:
    """The run of ``system`` as its observers and manipulators see it.

    ``system``: the resolved system; ``nodes``: component name -> :class:`Node`; ``plan``:
    the :class:`Plan` of its batches (the recorder views its recorded slices); ``runner``:
    the compiled loop once the run has chosen it (:mod:`orchestrator.engine.native`), else
    None."""

    def __init__(self, system: System, nodes: dict[str, Node], plan: Plan):
        self.system = system
        self.nodes = nodes
        self.plan = plan
        self.runner = None
        self._detached: dict[str, tuple] = {}

    def time(self, tick: int) -> float:
        """The simulated time of ``tick`` [s]."""
        return self.system.experiment.time(tick)

    def _variable(self, name: str):
        component, _, variable = name.partition(".")
        comp = next((c for c in self.system.components if c.name == component), None)
        if comp is None or variable not in comp.variables:
            raise KeyError(f"{name}: no such variable (expected component.variable)")
        return comp.variables[variable]

    def reader(self, names: list[str]):
        """``read() -> list``: the current values of the variables ``names``, in order."""
        variables = [self._variable(n) for n in names]
        batches = []  # (node, batch, positions of its values in the result)
        for position, var in enumerate(variables):
            node = self.nodes[var.component]
            group = next((g for g in batches if g[0] is node and g[3] == var.type), None)
            if group is None:
                group = (node, [], [], var.type)
                batches.append(group)
            group[1].append(var.reference)
            group[2].append(position)
        made = [(node, node.slave.batch(kind, refs, setter=False), where)
                for node, refs, where, kind in batches]  # fmt: skip

        def read() -> list:
            out = [None] * len(variables)
            for node, batch, where in made:
                node.slave.check(batch.function, batch.call())  # the caller knows the time
                for i, value in zip(where, batch.values):
                    out[i] = value
            return out

        return read

    def get(self, name: str):
        """The current value of one variable (a reader made and called once)."""
        var = self._variable(name)
        return self.nodes[var.component].slave.get_values([var.name])[var.name]

    def set(self, name: str, value) -> None:
        """Set an unconnected input or a tunable parameter now."""
        var = self._variable(name)
        self.nodes[var.component].slave.set_values({var.name: value})

    def override(self, name: str, value) -> None:
        """Hold the connected input ``name`` at ``value`` from the next step on (its
        connection detached; overriding it again changes the value)."""
        var = self._variable(name)
        values, index = self.plan.inputs[var.full]
        if var.full not in self._detached:
            self._detached[var.full] = self.nodes[var.component].detach(values, index)
        values[index] = value

    def release(self, name: str) -> None:
        """Give the connected input ``name`` back to its connection."""
        var = self._variable(name)
        detached = self._detached.pop(var.full, None)
        if detached is not None:
            self.nodes[var.component].attach(detached)

    def refresh(self, tick: int) -> None:
        """Bring the outputs read only on recorded ticks (the cold gets) up to date."""
        if self.runner is not None:
            self.runner.refresh(self.time(tick))
        else:
            read_cold(self.nodes.values(), self.time(tick))

    def row_recorder(self, slices):
        """``record(row address, time)`` of the compiled loop for ``slices`` (the recorder's
        fast path: :meth:`orchestrator.engine.native.CompiledLoop.recorder`), or None."""
        return None if self.runner is None else self.runner.recorder(slices)
