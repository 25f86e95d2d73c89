"""How a run ends: where it was (:class:`Lifecycle`), the record of its status
(:func:`finish`), the errors of a watchdog alarm (:func:`timeout_error`), the bounded cleanup
(:func:`cleanup`) and the :class:`orchestrator.engine.signals.Reaper`'s end of a run stuck in
native code (:func:`reap`). Each takes what it needs as parameters.

``info`` gets ``status`` (completed, failed, interrupted), ``message``, ``phase`` (where it
ended: instantiate, initialization, loop, terminate, free, completed), ``ticks_done``,
``simulated_time``, ``wall_time``, ``real_time_factor``, ``cleanup`` (pending, done, or what
was abandoned) and, after a signal, ``signal``.
"""

from __future__ import annotations

import signal
import time as clock

from ..errors import Interrupted, SimulationError, SlaveError, WriteError
from . import signals as bounds
from .signals import _ALARM, STOP_GRACE, Abandoned, bounded_cleanup


class Lifecycle:
    """Where a run is: shared by the execution, the cleanup and the reaper (a daemon thread
    reads it while the main thread is stuck).

    ``phase``: instantiate, initialization, loop, terminate or free; ``current``: the
    ``(component, FMI function)`` of the lifecycle call under way (outside the loop);
    ``algorithm``: the running algorithm, whose ``current`` node is the one being stepped;
    ``watchdog``: the step watchdog or None."""

    def __init__(self, watchdog=None):
        self.phase = "instantiate"
        self.current: tuple[str, str] | None = None
        self.algorithm = None
        self.watchdog = watchdog

    def call(self, slave, function: str, call, *args):
        """``call(*args)``, the FMI ``function`` of ``slave``, under the watchdog."""
        self.current = (slave.name, function)
        watchdog = self.watchdog
        if watchdog is None:
            return call(*args)
        watchdog.start()
        try:
            return call(*args)
        finally:
            watchdog.stop()

    def stuck(self) -> tuple[str, str]:
        """``(who, what)`` did not finish: ``("component c: ", "fmi3Terminate did not
        return")`` for a lifecycle call, the node being stepped in the loop."""
        if self.phase == "loop" or self.current is None:
            stepping = getattr(self.algorithm, "stepping", None)
            node = stepping() if stepping is not None else getattr(self.algorithm, "current", None)
            return (f"component {node.name}: " if node is not None else ""), "step did not finish"
        return f"component {self.current[0]}: ", f"{self.current[1]} did not return"


def finish(info: dict, failure, lifecycle: Lifecycle, experiment, tick: int, started: float):
    """Fill ``info`` with how the run ended (before the cleanup: ``cleanup`` pending)."""
    wall = clock.perf_counter() - started
    interrupted = isinstance(failure, KeyboardInterrupt)
    phase = "completed" if failure is None else lifecycle.phase
    if isinstance(failure, SlaveError) and phase in ("terminate", "free"):
        phase = "free" if failure.function.endswith("FreeInstance") else "terminate"
    info.update(
        status="completed" if failure is None else ("interrupted" if interrupted else "failed"),
        message=None if failure is None else str(failure) or "interrupted",
        phase=phase,
        ticks_done=tick,
        simulated_time=experiment.time(tick),
        wall_time=wall,
        real_time_factor=tick * experiment.step / wall if wall > 0 else None,
        cleanup="pending",
    )
    if interrupted:
        info["signal"] = signal.Signals(failure.signum).name


def report(record, info: dict, failure):
    """``record(info)`` (run.json); a write error becomes the failure when there was none."""
    if record is None:
        return failure
    try:
        record(info)
    except WriteError as error:
        info["run_json_error"] = str(error)
        return failure or error
    return failure


def timeout_error(lifecycle: Lifecycle, experiment, tick: int) -> SimulationError:
    """The watchdog's error: what did not finish within ``step_timeout``."""
    who, what = lifecycle.stuck()
    return SimulationError(
        f"{who}{what} within experiment.step_timeout = {experiment.step_timeout:g} s of wall "
        "time (watchdog)",
        experiment.time(tick),
    )


def cleanup(slaves, lifecycle: Lifecycle, experiment, time: float, signals, stopping: bool):
    """Terminate and free every instance; nothing on one that returned fatal. Each call
    for at most ``step_timeout`` or ``signals.CLEANUP_TIMEOUT`` seconds (``stopping``: at
    most :data:`STOP_GRACE`). Returns the first error of a terminate, an error for an
    abandoned call, or the ``Interrupted`` of a signal meanwhile (else None)."""
    limit = experiment.step_timeout or bounds.CLEANUP_TIMEOUT
    if stopping:
        limit = min(limit, STOP_GRACE)
    calls = []
    phases = {}  # FMI function -> the phase it belongs to
    for slave in slaves:
        if slave.dead or not slave.instantiated:
            continue
        slave.now = time
        calls.append((slave.name, slave.fmi.terminate, slave.terminate))
        calls.append((slave.name, slave.fmi.free, slave.free))
        phases.update({slave.fmi.terminate: "terminate", slave.fmi.free: "free"})
    if not calls:
        return None
    lifecycle.phase = "terminate"
    try:
        return bounded_cleanup(calls, limit, signals)
    except Abandoned as stuck:
        lifecycle.phase = phases[stuck.function]
        source = "experiment.step_timeout" if experiment.step_timeout else "the cleanup timeout"
        return SimulationError(
            f"component {stuck.component}: {stuck.function} did not return within "
            f"{stuck.limit:g} s of wall time ({source}): instance abandoned",
            time,
        )
    except Interrupted as error:
        during = getattr(error, "during", None)
        if during is not None:
            lifecycle.phase = phases[during[1]]
            error.args = (
                f"{error} while component {during[0]} was in {during[1]}: instance abandoned",
            )
        return error


def reap(info: dict, lifecycle: Lifecycle, experiment, observers, record, hard_exit,
         status: int, cause: int) -> None:  # fmt: skip
    """The :class:`Reaper`'s end of a run stuck in native code: every observer's end (the
    recorder flushes its rows), ``record(info)``, then ``hard_exit(status, message)``."""
    who, what = lifecycle.stuck()
    what = "a " + what if what.startswith("step") else what
    if cause == _ALARM:
        message = (
            f"{who}{what} within experiment.step_timeout = {experiment.step_timeout:g} s of "
            f"wall time (watchdog) nor {STOP_GRACE:g} s later (hung in native code): process "
            "ended, instance abandoned"
        )
    else:
        name = signal.Signals(cause).name
        message = (
            f"interrupted by {name}; {who}{what} within {STOP_GRACE:g} s (hung in native "
            "code): process ended, instance abandoned"
        )
        info["signal"] = name
    failure = SimulationError(message) if cause == _ALARM else Interrupted(cause)
    for observer in observers:
        try:
            observer.simulation_ended(None, failure)
        except Exception:  # noqa: BLE001 - ending the process: the others still end
            pass
    info.update(
        status="failed" if cause == _ALARM else "interrupted",
        message=message,
        phase=lifecycle.phase,
        ticks_done=None,
        cleanup="abandoned",
    )
    try:
        if record is not None:
            record(info)
    except Exception:  # noqa: BLE001 - the process ends: nothing more to report it to
        pass
    hard_exit(status, message)
