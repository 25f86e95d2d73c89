"""The execution's two extension points (libcosim's): observers and manipulators.

An :class:`Observer` is told what happens (libcosim's ``observer``); a :class:`Manipulator`
changes what happens (libcosim's ``manipulator``). The execution only steps time and calls
them: the recorder (:class:`orchestrator.engine.recorder.Recorder`: the result rows and the
streamed ``result.csv``) is an observer and the scheduler of the config's ``events:``
(:class:`orchestrator.engine.manipulators.EventScheduler`) a manipulator, both given by
:func:`orchestrator.simulation.simulate` before the ones a user passes
(``simulate(system, observers=[...], manipulators=[...])``).

The calls, in order (``tick`` is the number of base steps done; its time is
``run.time(tick)``):

1. ``setup(run)`` on each, once every FMU is instantiated and the batches are made, before
   initialization: ``run`` is the :class:`orchestrator.engine.view.RunView` (the system, the
   time of a tick, readers and writers of variables). An observer's :attr:`Observer.interval`
   is read after it;
2. ``simulation_initialized(0)`` on each observer after initialization;
3. the loop: before tick ``k`` is stepped, ``step_commencing(k)`` on each manipulator whose
   :meth:`Manipulator.next_tick` asked for ``k`` (then asked again, from ``k + 1``); after
   tick ``k`` (``tick = k + 1``), ``step_complete(tick)`` on each observer whose interval
   divides ``tick``. An observer or manipulator that is not due costs nothing on a tick:
   the loop runs from one due tick to the next;
4. ``simulation_ended(tick, failure)`` on each observer that was set up, when the run ends
   for any reason (``failure`` None after a complete run), before the instances are
   terminated: write what must survive here. An error raised there fails a run that had
   not failed. When a run stuck in an FMU's native code is ended from another thread (the
   CLI's hard exit), it is called from that thread with ``tick`` None, just before the
   process ends.

5. ``report(info)`` on each observer and manipulator just before the run's record
   (``run.json``) is written (at the end, and again after the cleanup): what it adds to the
   dict ``info`` is recorded (the real-time pacing's lag, say).

Every method has a default that does nothing, so a subclass writes only what it needs. What
an observer or manipulator raises during the run fails it like an FMU's error (an
:class:`orchestrator.errors.CosimError` as it is, anything else as a
:class:`orchestrator.errors.SimulationError` with its type and text).
"""

from __future__ import annotations


class Observer:
    """Told of the run (see the module docstring). ``interval``: ticks between calls of
    :meth:`step_complete` (None: never; set it before or in :meth:`setup`)."""

    interval: int | None = None

    def setup(self, run) -> None:
        """Once the slaves exist and the batches are made; ``run``: a RunView."""

    def simulation_initialized(self, tick: int) -> None:
        """After initialization (``tick`` 0): the first values of the outputs."""

    def step_complete(self, tick: int) -> None:
        """After the step that ends at ``tick``, every :attr:`interval` ticks."""

    def simulation_ended(self, tick: int | None, failure: BaseException | None) -> None:
        """The run ended at ``tick``: completed (``failure`` None), failed or interrupted."""

    def report(self, info: dict) -> None:
        """Add entries to ``info``, the run's record, before it is written."""


class Manipulator:
    """Acts on the run before the ticks it asks for (see the module docstring)."""

    def setup(self, run) -> None:
        """Once the slaves exist and the batches are made; ``run``: a RunView."""

    def next_tick(self, tick: int) -> int | None:
        """The first tick ``>= tick`` before whose step :meth:`step_commencing` must be
        called, or None: never again."""
        return None

    def step_commencing(self, tick: int) -> None:
        """Before the algorithm steps tick ``tick``."""

    def report(self, info: dict) -> None:
        """Add entries to ``info``, the run's record, before it is written."""


class Progress(Observer):
    """``progress(tick)`` every ``interval`` ticks and at the end of a complete run."""

    def __init__(self, progress, interval: int):
        self.progress = progress
        self.interval = interval
        self.last = 0

    def step_complete(self, tick: int) -> None:
        self.last = tick
        self.progress(tick)

    def simulation_ended(self, tick: int, failure: BaseException | None) -> None:
        if failure is None and tick != self.last:
            self.progress(tick)
