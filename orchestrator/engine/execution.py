"""The execution (libcosim's): slaves, initialization, the tick loop, failure handling.

``Execution(system).run()``:

1. instantiate every FMU, ``fmi2SetupExperiment``, set parameters and start values;
2. enter initialization mode and propagate connected values (get every source, set every
   target) until no target changes (Reals within ``init_tolerance`` relative), at most
   ``init_iterations`` rounds, else :class:`InitializationError` naming the inputs that still
   change; exit initialization mode; record the first row;
3. for each tick ``k`` of the base step: manipulators (``step_commencing``), the algorithm's
   step, the recorder every ``record_every`` ticks. Time is ``start + k * step``.
4. the outputs first: the streamed ``result.csv`` is flushed and closed and ``report(info)``
   (``simulate``: ``run.json``) is called with the status, *before* the cleanup;
5. terminate and free every instance (never one that returned fatal), each call bounded
   (:func:`orchestrator.engine.signals.bounded_cleanup`); an instance whose call does not return in
   time is abandoned, and ``report`` is called again when the cleanup changed the status.

``info["phase"]`` says where the run ended: ``instantiate``, ``initialization``, ``loop``,
``terminate``, ``free`` or ``completed``; ``info["cleanup"]`` is ``done``, ``pending`` (in the
``run.json`` written before the cleanup) or what was abandoned.

A failure (FMU error/discard/fatal status, an exception, a NaN or infinite output) stops the
loop; the rows recorded so far are kept (``.result`` on the raised error) and the error names
the component, the variable where known, and the simulated time. An error in
``fmi2Terminate`` after a complete run also fails the run (every row is kept).

Signals and the watchdog (``experiment.step_timeout``, over every FMI call from
``fmi2Instantiate`` to ``fmi2FreeInstance``): :mod:`orchestrator.engine.signals`. With ``hard_exit``
(the CLI), a run stuck in native code after a stop signal or a watchdog alarm is ended by
:class:`orchestrator.engine.signals.Reaper`: ``report`` is called with what is known and then
``hard_exit(status, message)``, which must end the process.

Slaves: each component is an :class:`orchestrator.fmi.slave.Slave` (its FMU) unless the
``slaves`` factory given to :class:`Execution` returns another kind for it (an
:class:`orchestrator.fmi.model_slave.ModelSlave`: the model run in process); both have the same
interface, so the loop, the batches and the recording are the same.
"""

from __future__ import annotations

import math
import signal
import time as clock
from datetime import UTC, datetime

import numpy as np

from ..errors import InitializationError, Interrupted, QuadtrackError, SimulationError, SlaveError
from ..fmi.slave import Slave, check
from ..fmi.slave3 import open_slave
from ..fmi.types import TYPES
from ..structure import System
from .algorithm import ALGORITHMS, Node, check_finite, gauss_seidel_order, pull, read_cold
from .ending import Ending
from .manipulators import Scheduler
from .observers import Recorder, WriteError, check_budget
from .signals import Reaper, Signals, StepTimeout

#: The types whose outputs are checked for NaN/inf after every read (FMI 2.0's Real, FMI 3.0's
#: Float64: the same 64-bit type; one such get per node, summed as doubles).
CHECKED_FINITE = ("Real", "Float64")


class Execution(Ending):
    def __init__(
        self,
        system: System,
        logging: bool = True,
        stream=None,
        slaves=None,
        report=None,
        hard_exit=None,
    ):
        """``stream``: path of the result CSV to stream the rows to (see observers);
        ``slaves``: a function of a :class:`Component` that returns its slave, or None for
        its FMU (the default for every component); ``report(info)``: writes the run's record
        (called before the cleanup, again after it if it changed the status); ``hard_exit(
        status, message)``: ends the process (the CLI; see the module docstring)."""
        self.system = system
        self.report = report
        self.hard_exit = hard_exit
        self.phase = "instantiate"
        self.current: tuple | None = None  # (component, FMI function) of a lifecycle call
        self.watchdog = None
        self.make_slave = slaves or (lambda component: None)
        self.logging = logging
        self.stream = stream
        self.slaves: list[Slave] = []
        self.nodes: dict[str, Node] = {}
        self.recorder: Recorder | None = None
        self.info: dict = {}

    # -- setup ------------------------------------------------------------------------------

    def _build(self) -> None:
        system = self.system
        exp = system.experiment
        for comp in system.components:
            slave = self.make_slave(comp) or open_slave(comp.name, comp.fmu, self.logging)
            slave.now = exp.start
            self.slaves.append(slave)  # cleaned up if instantiate returns (even failed)
            self._guarded(slave, "fmi2Instantiate", slave.instantiate)
            node = Node(comp.name, slave, comp.multiple, exp.step, slave.stepper())
            self.nodes[comp.name] = node
        recorded = {v.full for v in system.record}
        fed = {conn.source.full for conn in system.connections}
        sources: dict[str, list] = {name: [] for name in self.nodes}
        targets: dict[str, list] = {name: [] for name in self.nodes}
        for conn in system.connections:
            if conn.source.full not in recorded:
                sources[conn.source.component].append(conn.source)
            targets[conn.target.component].append(conn.target)
        unfed: dict[str, list] = {name: [] for name in self.nodes}
        for comp in system.components:  # every Real output is read: NaN/inf stop the run
            unfed[comp.name].extend(
                v
                for v in comp.variables.values()
                if v.causality == "output"
                and v.type in CHECKED_FINITE
                and v.full not in recorded
                and v.full not in fed
            )
        # batched gets, hot (the outputs that feed others: after every step) and cold (only
        # recorded or only checked: on recorded ticks, algorithm.read_cold; only for a
        # component that steps more often than rows are recorded, else all are hot); in
        # each the recorded variables first (the recorder views a prefix)
        out_slot: dict[str, tuple] = {}
        self.slots: dict[str, tuple] = {}
        slices = []
        columns = []
        for name, node in self.nodes.items():
            mine = [v for v in system.record if v.component == name]
            for kind in TYPES:
                rec = [v for v in mine if v.type == kind]
                extra = list({v.full: v for v in sources[name] if v.type == kind}.values())
                cold_extra = [v for v in unfed[name] if v.type == kind]
                if node.multiple < system.record_every:
                    hot_rec = [v for v in rec if v.full in fed]
                    cold_rec = [v for v in rec if v.full not in fed]
                else:
                    hot_rec, cold_rec, extra, cold_extra = rec, [], extra + cold_extra, []
                for chosen, n_rec, hot in (
                    (hot_rec + extra, len(hot_rec), True),
                    (cold_rec + cold_extra, len(cold_rec), False),
                ):
                    if not chosen:
                        continue
                    batch = node.slave.batch(kind, [v.reference for v in chosen], setter=False)
                    (node.gets if hot else node.cold).append(batch)
                    for i, v in enumerate(chosen):
                        out_slot[v.full] = (batch.values, i)
                    if kind in CHECKED_FINITE and hot:
                        node.real_get = batch
                        node.real_names = [v.name for v in chosen]
                    elif kind in CHECKED_FINITE:
                        node.cold_real = batch
                        node.cold_real_names = [v.name for v in chosen]
                    if n_rec:
                        view = np.ctypeslib.as_array(batch.values)[:n_rec]
                        slices.append((view, 1 + len(columns), 1 + len(columns) + n_rec))
                        columns.extend(chosen[:n_rec])
                ins = [v for v in targets[name] if v.type == kind]
                if ins:
                    batch = node.slave.batch(kind, [v.reference for v in ins], setter=True)
                    node.sets.append(batch)
                    for i, v in enumerate(ins):
                        self.slots[v.full] = (batch.values, i)
        for conn in system.connections:
            node = self.nodes[conn.target.component]
            values, i = self.slots[conn.target.full]
            src_values, j = out_slot[conn.source.full]
            if (conn.factor, conn.offset) == (1.0, 0.0):
                node.pulls.append((values, i, src_values, j))
            else:
                node.scaled.append((values, i, src_values, j, conn.factor, conn.offset))
        rows = exp.ticks // system.record_every + 1
        recorder = self.recorder = Recorder(
            columns,
            slices,
            rows,
            system.record_every,
            exp.start,
            exp.step,
            stream=self.stream,
            order=system.record,
        )
        record, nodes = recorder.record, list(self.nodes.values())

        def read_cold_and_record(tick: int) -> None:
            read_cold(nodes, exp.time(tick))
            record(tick)

        recorder.record = read_cold_and_record

    def _initialize(self) -> None:
        system = self.system
        exp = system.experiment
        guarded = self._guarded
        for comp, slave in zip(system.components, self.slaves):
            guarded(slave, "fmi2SetupExperiment", slave.setup, exp.start, exp.stop)
            guarded(slave, "fmi2Set*", slave.set_values, dict(comp.values))
        for slave in self.slaves:
            guarded(slave, "fmi2EnterInitializationMode", slave.enter_initialization)
        nodes = list(self.nodes.values())
        previous = None
        for _round in range(exp.init_iterations + 1):
            for node in nodes:
                for batch in node.gets:
                    check(node.slave, batch.function, guarded(node.slave, batch), exp.start)
            for node in nodes:
                pull(node)
            current = {f: values[i] for f, (values, i) in self.slots.items()}
            if previous is not None:
                moving = [f for f, v in current.items() if not _same(previous[f], v, exp)]
                if not moving:
                    break
            for node in nodes:
                for batch in node.sets:
                    check(node.slave, batch.function, guarded(node.slave, batch), exp.start)
            previous = current
        else:
            detail = ", ".join(_change(f, previous[f], current[f]) for f in moving[:3])
            raise InitializationError(
                f"initialization did not converge in {exp.init_iterations} iterations "
                f"(experiment.init_iterations): still changing: {detail}",
                exp.start,
            )
        self.info["init_iterations"] = _round
        for slave in self.slaves:
            guarded(slave, "fmi2ExitInitializationMode", slave.exit_initialization)
        # what the FMUs said at initialization (e.g. how a model's numerics run): run.json
        self.info["initialization_log"] = {
            s.name: [m for status, m in s.messages if status == 0] for s in self.slaves
        }
        for node in nodes:
            for batch in node.gets:
                check(node.slave, batch.function, guarded(node.slave, batch), exp.start)
            if node.real_get is not None:  # a NaN from initialization is named as such
                check_finite(node, exp.start, when="after initialization")

    def _guarded(self, slave, function, call=None, *args):
        """``call(*args)`` (``function`` may be a Batch: its call) under the watchdog."""
        if call is None:
            function, call = function.function, function.call
        self.current = (slave.name, function)
        watchdog = self.watchdog
        if watchdog is None:
            return call(*args)
        watchdog.start()
        try:
            return call(*args)
        finally:
            watchdog.stop()

    # -- the loop ---------------------------------------------------------------------------

    def run(self, progress=None, chunk: int = 2000) -> np.ndarray:
        """Run to the stop time; ``progress(tick)`` is called every ``chunk`` ticks.

        Returns the structured result; raises :class:`SimulationError` (with ``.result``
        and ``.info``) on failure, ``KeyboardInterrupt`` (after cleaning up) on Ctrl-C."""
        system = self.system
        exp = system.experiment
        check_budget(system, streamed=self.stream is not None)
        started = clock.perf_counter()
        self.info["started"] = datetime.now(UTC).isoformat(timespec="seconds")
        failure: BaseException | None = None
        tick = 0
        signals = Signals(exp.step_timeout)
        self.watchdog = signals.watchdog
        reaper = None if self.hard_exit is None else Reaper(self._reap)
        try:
            signals.armed = True
            self._build()
            self.phase = "initialization"
            self._initialize()
            self.phase = "loop"
            order, delayed = gauss_seidel_order(
                list(self.nodes),
                [(c.source.component, c.target.component) for c in system.connections],
            )
            self.info["order"] = order if exp.algorithm == "gauss-seidel" else list(self.nodes)
            self.info["delayed"] = sorted(f"{s} -> {d}" for s, d in delayed)
            nodes = [self.nodes[n] for n in self.info["order"]]
            algorithm = ALGORITHMS[exp.algorithm](nodes, exp.start, exp.step, exp.ticks)
            scheduler = Scheduler(system.events, self.nodes, self.slots)
            recorder = self.recorder
            recorder.record(0)
            self.info["setup_wall_time"] = clock.perf_counter() - started
            every = system.record_every
            step = algorithm.step
            watchdog = signals.watchdog
            n = exp.ticks
            while tick < n:
                if scheduler.next_tick == tick:
                    scheduler.step_commencing(tick)
                end = min(n, tick + chunk)
                if scheduler.next_tick is not None:
                    end = min(end, max(scheduler.next_tick, tick + 1))
                while tick < end:  # the tick loop: step, advance time, record
                    if watchdog is not None:
                        watchdog.start()
                    step(tick)
                    if watchdog is not None:
                        watchdog.stop()
                    tick += 1
                    if tick % every == 0:
                        recorder.record(tick)
                if progress is not None:
                    progress(tick)
        except KeyboardInterrupt as error:
            failure = error if isinstance(error, Interrupted) else Interrupted(signal.SIGINT)
        except StepTimeout:
            signals.timed_out = True
            failure = self._timeout(None, tick)
        except QuadtrackError as error:
            failure = error
            if signals.received is not None:  # the signal landed inside an FMU's code
                failure = Interrupted(signals.received)
            elif signals.timed_out and isinstance(error, SlaveError):
                failure = self._timeout(error.component, tick)
        except Exception as error:  # a bug or an FMU that raised through ctypes
            failure = SimulationError(f"{type(error).__name__}: {error}", exp.time(tick))
        signals.armed = False  # the outputs: a signal now only marks
        if signals.alarm:
            signal.setitimer(signal.ITIMER_REAL, 0.0)
        ended = exp.time(tick)
        # the outputs first (result.csv closed, run.json), then the bounded cleanup
        try:
            if self.recorder is not None:
                try:
                    self.recorder.close()
                except WriteError as error:
                    failure = failure or error
            self._finish(failure, tick, started)
            failure = self._report(failure)
        finally:
            if reaper is not None:
                reaper.reached()
        try:
            ending = self._cleanup(ended, signals, stopping=signals.received is not None)
        finally:
            signals.restore()
        if ending is not None:
            if failure is None:
                failure = ending
                self._finish(failure, tick, started)
            self.info["cleanup"] = str(ending) or "interrupted"
        else:
            self.info["cleanup"] = "done"
        failure = self._report(failure)  # run.json again: the cleanup's outcome
        result = self.recorder.result(system.record) if self.recorder is not None else None
        if failure is not None:
            failure.result = result
            failure.info = self.info
            raise failure
        return result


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
