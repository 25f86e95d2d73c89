"""The execution (libcosim's): it steps time and calls its observers and manipulators.

``Execution(system, observers, manipulators).run()``, each part a small function:

1. :func:`open_slaves`: a slave per component (an FMU's, or what the ``slaves`` factory
   returns for it), each instantiated; :func:`orchestrator.engine.plan.plan_batches`: the
   batched gets and sets and the pulls; ``setup(run)`` of every observer and manipulator
   (:mod:`orchestrator.engine.observers`);
2. :func:`orchestrator.engine.initialization.initialize`: set up the experiment, set
   parameters and start values, propagate connected values in initialization mode to a fixed
   point; ``simulation_initialized(0)`` of every observer;
3. :func:`step_ticks`: for each tick ``k`` of the base step, the manipulators due at ``k``,
   the algorithm's step, the observers due at ``k + 1``; time is ``start + k * step``;
4. the outputs first: ``simulation_ended`` of every observer (the recorder closes
   ``result.csv``) and ``report(info)`` (``simulate``: ``run.json``) with the status,
   *before* the cleanup;
5. terminate and free every instance (never one that returned fatal), each call bounded
   (:func:`orchestrator.engine.ending.cleanup`); an instance whose call does not return in
   time is abandoned, and ``report`` is called again with the cleanup's outcome.

``info["phase"]`` says where the run ended: ``instantiate``, ``initialization``, ``loop``,
``terminate``, ``free`` or ``completed``; ``info["cleanup"]`` is ``done``, ``pending`` (in the
``run.json`` written before the cleanup) or what was abandoned.

A failure (an FMU error/discard/fatal status, an exception, a NaN or infinite output) stops
the loop and is raised, with ``.info``, after the cleanup; the error names the component, the
FMI function of its version, the variable where known, and the simulated time. An error of a
terminate after a complete run also fails the run.

Signals and the watchdog (``experiment.step_timeout``, over every FMI call from the
instantiation to the freeing of the instances): :mod:`orchestrator.engine.signals`. With
``hard_exit`` (a command line), a run stuck in native code after a stop signal or a watchdog
alarm is ended by :class:`orchestrator.engine.signals.Reaper`
(:func:`orchestrator.engine.ending.reap`): the observers end, ``report`` is called with what
is known and then ``hard_exit(status, message)``, which must end the process
(:func:`orchestrator.engine.signals.end_process`).

Slaves: each component is an :class:`orchestrator.fmi.slave.Slave` (its FMU, instantiated with
``environment`` set) unless the ``slaves`` factory returns another kind for it (an
:class:`orchestrator.fmi.model_slave.ModelSlave`: the model run in process); both have the
same interface, so the loop, the batches and the recording are the same.
"""

from __future__ import annotations

import heapq
import signal
import time as clock
from datetime import UTC, datetime

from ..errors import CosimError, Interrupted, SimulationError, SlaveError
from ..fmi.slave import open_slave
from ..structure import System
from . import ending, native
from .algorithm import ALGORITHMS, FixedStep, gauss_seidel_order
from .initialization import initialize
from .node import Node
from .plan import plan_batches
from .signals import Reaper, Signals, StepTimeout
from .view import RunView


def open_slaves(system: System, slaves: list, lifecycle, make_slave, logging: bool,
                environment) -> None:  # fmt: skip
    """Append a slave per component to ``slaves`` and instantiate it under the watchdog (a
    slave is in the list, to be cleaned up, before its instantiation: even a failed one)."""
    for comp in system.components:
        slave = make_slave(comp) or open_slave(comp.name, comp.fmu, logging, environment)
        slave.now = system.experiment.start
        slaves.append(slave)
        lifecycle.call(slave, slave.fmi.instantiate, slave.instantiate)


def make_nodes(system: System, slaves) -> dict[str, Node]:
    """A :class:`Node` per component (in declaration order) over its instantiated slave."""
    step = system.experiment.step
    return {
        comp.name: Node(comp.name, slave, comp.multiple, step, slave.stepper())
        for comp, slave in zip(system.components, slaves)
    }


def _due(tick: int, when: int | None, never: int) -> int:
    """A manipulator's answer as a tick the loop can reach: never before ``tick``; ``never``
    (the stop tick, which is not stepped) for None."""
    return never if when is None else max(tick, when)


def step_ticks(step, ticks: int, observers, manipulators, watchdog, start: int = 0,
               runner=None) -> int:  # fmt: skip
    """Step ticks ``start`` to ``ticks`` with ``step(k)``, calling each manipulator before the
    ticks its ``next_tick`` asks for and each observer every ``interval`` ticks (those due at
    one tick in the order given); between two due ticks the loop does nothing else. Returns
    the tick reached (``.tick`` of an error raised on the way holds it too).

    ``runner`` (:class:`orchestrator.engine.native.CompiledLoop`): steps the ticks between
    two due ticks itself, watchdog included (``runner.run(tick, end)``; ``runner.tick`` is
    the tick it reached), instead of ``step``."""
    # the observers on a heap of (next due tick, position, interval, observer); the
    # manipulators as [next due tick, manipulator]; the nearest due tick of each kind apart,
    # so that a stretch between two due ticks costs two comparisons
    due = [((start // o.interval + 1) * o.interval, i, o.interval, o)
           for i, o in enumerate(observers) if o.interval]  # fmt: skip
    heapq.heapify(due)
    acting = [[_due(start, m.next_tick(start), ticks), m] for m in manipulators]
    next_observer = due[0][0] if due else ticks + 1  # (the stop tick is observed too)
    next_manipulator = min([entry[0] for entry in acting], default=ticks)
    tick = start
    try:
        while tick < ticks:
            if tick == next_manipulator:
                for entry in acting:
                    if entry[0] == tick:
                        entry[1].step_commencing(tick)
                        entry[0] = _due(tick + 1, entry[1].next_tick(tick + 1), ticks)
                next_manipulator = min([entry[0] for entry in acting])
            end = next_observer if next_observer < next_manipulator else next_manipulator
            if runner is not None and tick < end:  # the compiled loop
                try:
                    tick = runner.run(tick, end)
                finally:
                    tick = runner.tick
            while tick < end:  # the tick loop: step, advance time
                if watchdog is not None:
                    watchdog.start()
                step(tick)
                if watchdog is not None:
                    watchdog.stop()
                tick += 1
            if tick == next_observer:
                while due[0][0] == tick:
                    _when, i, every, observer = due[0]
                    observer.step_complete(tick)
                    heapq.heapreplace(due, (tick + every, i, every, observer))
                next_observer = due[0][0]
    except BaseException as error:
        error.tick = tick
        raise
    return tick


class Execution:
    """One run of ``system`` (see the module docstring); :meth:`run` returns its ``info``."""

    def __init__(
        self,
        system: System,
        observers=(),
        manipulators=(),
        slaves=None,
        logging: bool = True,
        environment=None,
        report=None,
        hard_exit=None,
        loop: str | None = None,
    ):
        """``observers``, ``manipulators``: see :mod:`orchestrator.engine.observers` (the
        recorder and the event scheduler are among them only if given: ``simulate`` gives
        them); ``slaves``: a function of a :class:`Component` that returns its slave, or
        None for its FMU; ``environment``: variables set while each FMU is instantiated;
        ``report(info)``: writes the run's record (called before the cleanup, again after
        it); ``hard_exit(status, message)``: ends the process (see the module docstring);
        ``loop``: ``"python"`` or ``"compiled"`` (:func:`orchestrator.engine.native.choose`;
        None: the compiled loop where it can run)."""
        self.system = system
        self.observers = list(observers)
        self.watching: list = []  # the observers set up: those told of the end
        self.manipulators = list(manipulators)
        self.make_slave = slaves or (lambda component: None)
        self.logging = logging
        self.environment = environment
        self.report = None if report is None else self._record(report)
        self.hard_exit = hard_exit
        self.loop = native.checked(loop)
        self.runner = None
        self.slaves: list = []
        self.info: dict = {}

    def _record(self, report):
        """``report`` after every observer's and manipulator's ``report(info)`` (what each
        adds to the run's record: the pacing's lag, say)."""

        def record(info: dict) -> None:
            for part in [*self.watching, *self.manipulators]:
                add = getattr(part, "report", None)
                if add is not None:
                    add(info)
            report(info)

        return record

    def _start(self, lifecycle, watchdog=None) -> FixedStep:
        """Slaves, nodes, plan and the observers' setup, initialization; the algorithm."""
        system, exp = self.system, self.system.experiment
        open_slaves(system, self.slaves, lifecycle, self.make_slave, self.logging,
                    self.environment)  # fmt: skip
        nodes = make_nodes(system, self.slaves)
        run = RunView(system, nodes, plan_batches(system, nodes))
        for observer in self.observers:
            observer.setup(run)
            self.watching.append(observer)
        for manipulator in self.manipulators:
            manipulator.setup(run)
        lifecycle.phase = "initialization"
        initialize(system, self.slaves, nodes, run.plan, lifecycle.call, self.info)
        lifecycle.phase = "loop"
        names = list(nodes)
        edges = [(c.source.component, c.target.component) for c in system.connections]
        kind = ALGORITHMS[exp.algorithm]
        self.info["order"] = kind.order(names, edges)
        self.info["delayed"] = sorted(f"{s} -> {d}" for s, d in gauss_seidel_order(names, edges)[1])
        algorithm = kind([nodes[n] for n in self.info["order"]], exp.start, exp.step, exp.ticks)
        lifecycle.algorithm = algorithm
        algorithm.runner, self.info["loop"] = native.choose(algorithm, watchdog, self.loop,
                                                            list(nodes.values()))  # fmt: skip
        run.runner = algorithm.runner
        for observer in self.observers:
            observer.simulation_initialized(0)
        return algorithm

    def run(self) -> dict:
        """Run to the stop time; returns ``info``. Raises the failure (a
        :class:`SimulationError`, ``KeyboardInterrupt`` on Ctrl-C, ...) with ``.info``,
        after cleaning up."""
        exp = self.system.experiment
        started = clock.perf_counter()
        self.info["started"] = datetime.now(UTC).isoformat(timespec="seconds")
        failure: BaseException | None = None
        tick = 0
        signals = Signals(exp.step_timeout)
        lifecycle = ending.Lifecycle(signals.watchdog)

        def reap(status: int, cause: int) -> None:  # from the Reaper's daemon thread
            ending.reap(self.info, lifecycle, exp, list(self.watching), self.report,
                        self.hard_exit, status, cause)  # fmt: skip

        reaper = None if self.hard_exit is None else Reaper(reap)
        try:
            signals.armed = True
            algorithm = self._start(lifecycle, signals.watchdog)
            self.info["setup_wall_time"] = clock.perf_counter() - started
            tick = step_ticks(algorithm.step, exp.ticks, self.observers, self.manipulators,
                              signals.watchdog, runner=algorithm.runner)  # fmt: skip
        except BaseException as error:  # noqa: BLE001 - every failure ends the run one way
            tick = getattr(error, "tick", tick)
            failure = self._failure(error, signals, lifecycle, tick)
        runner = getattr(lifecycle.algorithm, "runner", None)
        if runner is not None and runner.profiling:
            self.info["loop_profile"] = runner.profile()
        signals.armed = False  # the outputs: a signal now only marks
        if signals.alarm:
            signal.setitimer(signal.ITIMER_REAL, 0.0)
        try:  # the outputs first (the observers' end, run.json), then the bounded cleanup
            failure = self._end_observers(tick, failure)
            ending.finish(self.info, failure, lifecycle, exp, tick, started)
            failure = ending.report(self.report, self.info, failure)
        finally:
            if reaper is not None:
                reaper.reached()
        try:
            late = ending.cleanup(self.slaves, lifecycle, exp, exp.time(tick), signals,
                                  stopping=signals.received is not None)  # fmt: skip
        finally:
            signals.restore()
        if late is not None and failure is None:
            failure = late
            ending.finish(self.info, failure, lifecycle, exp, tick, started)
        self.info["cleanup"] = "done" if late is None else str(late) or "interrupted"
        failure = ending.report(self.report, self.info, failure)  # the cleanup's outcome
        if failure is not None:
            failure.info = self.info
            raise failure
        return self.info

    def _failure(self, error: BaseException, signals, lifecycle, tick: int) -> BaseException:
        """What the run failed with, said as the user needs it."""
        exp = self.system.experiment
        if isinstance(error, KeyboardInterrupt):
            return error if isinstance(error, Interrupted) else Interrupted(signal.SIGINT)
        if isinstance(error, StepTimeout):
            signals.timed_out = True
            return ending.timeout_error(lifecycle, exp, tick)
        if isinstance(error, CosimError):
            if signals.received is not None:  # the signal landed inside an FMU's code
                return Interrupted(signals.received)
            if signals.timed_out and isinstance(error, SlaveError):
                return ending.timeout_error(lifecycle, exp, tick)
            return error
        if isinstance(error, Exception):  # a bug, an FMU that raised through ctypes
            return SimulationError(f"{type(error).__name__}: {error}", exp.time(tick))
        raise error  # SystemExit and the like: not a failure of the run

    def _end_observers(self, tick: int, failure):
        """``simulation_ended`` of every observer that was set up; the first error fails a
        run that had not failed (a full disk while the recorder writes its last block)."""
        for observer in self.watching:
            try:
                observer.simulation_ended(tick, failure)
            except CosimError as error:
                failure = failure or error
            except Exception as error:  # noqa: BLE001 - a user's observer: one line
                failure = failure or SimulationError(
                    f"observer {type(observer).__name__}: {type(error).__name__}: {error}",
                    self.system.experiment.time(tick),
                )
        return failure
