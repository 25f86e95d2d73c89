"""The batch plan of a system: which outputs each node reads when, which inputs it sets, and
the pulls between them (:mod:`orchestrator.engine.node`).

For each node and FMI type:

* **hot gets**: the outputs that feed another component, read after every step of the node;
* **cold gets**: the outputs only recorded, or only checked for NaN (every 64-bit float
  output that nothing else reads), read on recorded ticks only. Only for a node that steps
  more often than rows are recorded: for the others every read is hot (a cold read would
  happen as often);
* in each get the recorded variables first, so that the recorder views a prefix of the
  batch's values (:attr:`Plan.slices`);
* **sets**: the connected inputs, one batch.

Then each connection becomes a pull from its source's output slot into its target's input
slot. Nothing here calls an FMU but to make the batches.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..fmi.types import TYPES
from ..structure import System, Variable
from .node import Node

#: The types whose outputs are checked for NaN/inf after every read (FMI 2.0's Real, FMI 3.0's
#: Float64: the same 64-bit type, one such get per node, summed as doubles; and FMI 3.0's
#: Float32, summed as floats).
CHECKED_FINITE = ("Real", "Float64", "Float32")


@dataclass
class Plan:
    """Where every value the master moves lives once the batches are made.

    ``inputs``: ``'comp.var'`` -> ``(values, index)`` of a connected input's slot in its
    node's set; ``outputs``: the same for every output read; ``columns``: the recorded
    variables in the order of ``slices``, ``(view, first, last)`` with ``view`` a numpy view
    of a get batch's values whose first entries are the columns ``first:last`` of a row
    (column 0 is the time)."""

    inputs: dict[str, tuple] = field(default_factory=dict)
    #: every output read at least once in initialization (a failed initialization still
    #: records the initial row then)
    initial_read: bool = False
    outputs: dict[str, tuple] = field(default_factory=dict)
    columns: list[Variable] = field(default_factory=list)
    slices: list[tuple] = field(default_factory=list)


def _reads(system: System) -> tuple[dict, dict, dict]:
    """Per component: the outputs read for others (not recorded: those are read anyway),
    the inputs set, and the 64-bit float outputs nobody reads (read to check them)."""
    recorded = {v.full for v in system.record}
    fed = {conn.source.full for conn in system.connections}
    names = [c.name for c in system.components]
    sources: dict[str, list] = {name: [] for name in names}
    targets: dict[str, list] = {name: [] for name in names}
    for conn in system.connections:
        if conn.source.full not in recorded:
            sources[conn.source.component].append(conn.source)
        targets[conn.target.component].append(conn.target)
    unread = {
        comp.name: [
            v for v in comp.variables.values()
            if v.causality == "output" and v.type in CHECKED_FINITE
            and v.full not in recorded and v.full not in fed
        ]
        for comp in system.components
    }  # fmt: skip
    return sources, targets, unread


def _gets(plan: Plan, node: Node, kind: str, hot: list, n_hot: int, cold: list, n_cold: int):
    """The hot and the cold get of ``node`` for type ``kind`` (the first ``n_*`` of each
    recorded), with their output slots and recorded columns."""
    for chosen, n_recorded, is_hot in ((hot, n_hot, True), (cold, n_cold, False)):
        if not chosen:
            continue
        batch = node.slave.batch(kind, [v.reference for v in chosen], setter=False)
        node.add_get(batch, [v.name for v in chosen], is_hot, kind in CHECKED_FINITE)
        for i, v in enumerate(chosen):
            plan.outputs[v.full] = (batch.values, i)
        if n_recorded:
            first = 1 + len(plan.columns)
            view = np.ctypeslib.as_array(batch.values)[:n_recorded]
            plan.slices.append((view, first, first + n_recorded))
            plan.columns.extend(chosen[:n_recorded])


def _set(plan: Plan, node: Node, kind: str, inputs: list) -> None:
    if inputs:
        batch = node.slave.batch(kind, [v.reference for v in inputs], setter=True)
        node.add_set(batch)
        for i, v in enumerate(inputs):
            plan.inputs[v.full] = (batch.values, i)


def plan_batches(system: System, nodes: dict[str, Node]) -> Plan:
    """Make every node's batches and pulls for ``system`` (see the module docstring)."""
    plan = Plan()
    sources, targets, unread = _reads(system)
    fed = {conn.source.full for conn in system.connections}
    for name, node in nodes.items():
        mine = [v for v in system.record if v.component == name]
        for kind in TYPES:
            recorded = [v for v in mine if v.type == kind]
            extra = list({v.full: v for v in sources[name] if v.type == kind}.values())
            checked = [v for v in unread[name] if v.type == kind]
            if node.multiple < system.record_every:
                hot = [v for v in recorded if v.full in fed]
                cold = [v for v in recorded if v.full not in fed]
                _gets(plan, node, kind, hot + extra, len(hot), cold + checked, len(cold))
            else:
                _gets(plan, node, kind, recorded + extra + checked, len(recorded), [], 0)
            _set(plan, node, kind, [v for v in targets[name] if v.type == kind])
    for conn in system.connections:
        target, i = plan.inputs[conn.target.full]
        source, j = plan.outputs[conn.source.full]
        nodes[conn.target.component].connect(target, i, source, j, conn.factor, conn.offset)
    return plan
