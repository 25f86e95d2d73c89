"""Time-scheduled events (libcosim's scenario manipulator): the config's ``events:``, set an
input or a tunable parameter at a tick, for good or for a window; the default manipulator of
:func:`orchestrator.simulation.simulate`.

An event acts in ``step_commencing(k)``, before the algorithm steps tick ``k`` (so an event at
``t`` is seen by the step that starts at ``t``):

* an unconnected input or a tunable parameter is set once (:meth:`RunView.set`); at the end of
  a window it is set back to the value it had when the window opened;
* a connected input is overridden (:meth:`RunView.override`): its connection is detached and
  the slot in the target's batched set holds the event's value; at the end of the window the
  connection is restored (:meth:`RunView.release`).

Nothing runs on ticks without an event: the execution asks :meth:`EventScheduler.next_tick`.
"""

from __future__ import annotations

from ..structure import Event
from .observers import Manipulator


class EventScheduler(Manipulator):
    """The events of ``events`` (default: the system's, read in :meth:`setup`)."""

    def __init__(self, events: tuple[Event, ...] | None = None):
        self.events = events
        self.actions: list[tuple[int, int, Event]] = []
        self.position = 0
        self.saved: dict[int, object] = {}

    def setup(self, run) -> None:
        self.run = run
        events = run.system.events if self.events is None else self.events
        actions = []
        for event in events:
            actions.append((event.tick, 0, event))
            if event.end_tick is not None:
                actions.append((event.end_tick, 1, event))
        # at one tick: ends of windows first, then starts (a new window wins)
        self.actions = sorted(actions, key=lambda a: (a[0], a[1] == 0))
        self.position = 0

    def next_tick(self, tick: int) -> int | None:
        if self.position < len(self.actions):
            return max(tick, self.actions[self.position][0])
        return None

    def step_commencing(self, tick: int) -> None:
        while self.position < len(self.actions) and self.actions[self.position][0] <= tick:
            _tick, ending, event = self.actions[self.position]
            self.position += 1
            if ending:
                self._end(event)
            else:
                self._start(event)

    def _start(self, event: Event) -> None:
        name = event.variable.full
        if event.connected:
            self.run.override(name, event.value)
            return
        if event.end_tick is not None:
            self.saved[id(event)] = self.run.get(name)
        self.run.set(name, event.value)

    def _end(self, event: Event) -> None:
        name = event.variable.full
        if event.connected:
            self.run.release(name)
        else:
            self.run.set(name, self.saved.pop(id(event)))
