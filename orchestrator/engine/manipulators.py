"""Time-scheduled events (libcosim's manipulators): set an input or a tunable parameter at a
tick, for good or for a window.

An event acts in ``step_commencing(k)``, before the algorithm steps tick ``k`` (so an event at
``t`` is seen by the step that starts at ``t``):

* an unconnected input or a tunable parameter is set once with ``fmi2Set<Type>``; at the end of
  a window it is set back to the value it had when the window opened;
* a connected input is overridden: its connection is detached and the slot in the target's
  batched set holds the event's value; at the end of the window the connection is restored.

Nothing runs on ticks without an event: the execution asks for :attr:`next_tick`.
"""

from __future__ import annotations

from ..structure import Event


class Scheduler:
    def __init__(self, events, nodes: dict, slots: dict):
        """``nodes``: component name -> Node; ``slots``: 'comp.var' -> (values, index) of a
        connected input's slot in its node's batched set."""
        self.nodes = nodes
        self.slots = slots
        actions = []
        for event in events:
            actions.append((event.tick, 0, event))
            if event.end_tick is not None:
                actions.append((event.end_tick, 1, event))
        # at one tick: ends of windows first, then starts (a new window wins)
        self.actions = sorted(actions, key=lambda a: (a[0], a[1] == 0))
        self.position = 0
        self.saved: dict[int, object] = {}
        self.detached: dict[str, tuple[list, tuple]] = {}

    @property
    def next_tick(self) -> int | None:
        if self.position < len(self.actions):
            return self.actions[self.position][0]
        return None

    def step_commencing(self, k: int) -> None:
        while self.position < len(self.actions) and self.actions[self.position][0] <= k:
            _tick, ending, event = self.actions[self.position]
            self.position += 1
            if ending:
                self._end(event)
            else:
                self._start(event)

    def _start(self, event: Event) -> None:
        var = event.variable
        node = self.nodes[var.component]
        if event.connected:
            values, index = self.slots[var.full]
            if var.full not in self.detached:
                self.detached[var.full] = self._detach(node, values, index)
            values[index] = event.value
        else:
            if event.end_tick is not None:
                self.saved[id(event)] = node.slave.get_values([var.name])[var.name]
            node.slave.set_values({var.name: event.value})

    def _end(self, event: Event) -> None:
        var = event.variable
        node = self.nodes[var.component]
        if event.connected:
            detached = self.detached.pop(var.full, None)
            if detached is not None:
                node.pulls.extend(detached[0])
                node.scaled.extend(detached[1])
        else:
            node.slave.set_values({var.name: self.saved.pop(id(event))})

    @staticmethod
    def _detach(node, values, index):
        def feeds(pull):
            return pull[0] is values and pull[1] == index

        plain = [p for p in node.pulls if feeds(p)]
        scaled = [p for p in node.scaled if feeds(p)]
        node.pulls[:] = [p for p in node.pulls if not feeds(p)]
        node.scaled[:] = [p for p in node.scaled if not feeds(p)]
        return plain, scaled
