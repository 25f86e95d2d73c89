"""How a run ends (the second half of :class:`orchestrator.engine.execution.Execution`): the
record of its status, the bounded cleanup, and the
:class:`orchestrator.engine.signals.Reaper`'s end of a run stuck in native code.

``info`` gets ``status`` (completed, failed, interrupted), ``message``, ``phase`` (where it
ended: instantiate, initialization, loop, terminate, free, completed), ``ticks_done``,
``rows`` (rows kept), ``cleanup`` (pending, done, or what was abandoned) and, after a signal,
``signal``.
"""

from __future__ import annotations

import signal
import time as clock

from ..errors import Interrupted, SimulationError, SlaveError
from . import signals as bounds
from .observers import WriteError
from .signals import _ALARM, STOP_GRACE, Abandoned, bounded_cleanup


class Ending:
    """Mixed into :class:`orchestrator.engine.execution.Execution` (``system``, ``info``,
    ``recorder``, ``slaves``, ``phase``, ``current``, ``report``, ``hard_exit``)."""

    def _finish(self, failure, tick: int, started: float) -> None:
        """Fill ``info`` with how the run ended (before the cleanup: ``cleanup`` pending)."""
        exp = self.system.experiment
        wall = clock.perf_counter() - started
        interrupted = isinstance(failure, KeyboardInterrupt)
        phase = "completed" if failure is None else self.phase
        if isinstance(failure, SlaveError) and self.phase in ("terminate", "free"):
            phase = "free" if failure.function == "fmi2FreeInstance" else "terminate"
        self.info.update(
            status="completed" if failure is None else ("interrupted" if interrupted else "failed"),
            message=None if failure is None else str(failure) or "interrupted",
            phase=phase,
            ticks_done=tick,
            simulated_time=exp.time(tick),
            rows=None if self.recorder is None else self.recorder.count(),
            wall_time=wall,
            real_time_factor=tick * exp.step / wall if wall > 0 else None,
            cleanup="pending",
        )
        if interrupted:
            self.info["signal"] = signal.Signals(failure.signum).name

    def _report(self, failure):
        """``report(info)``; a write error becomes the failure when there was none."""
        if self.report is None:
            return failure
        try:
            self.report(self.info)
        except WriteError as error:
            self.info["run_json_error"] = str(error)
            return failure or error
        return failure

    def _timeout(self, component: str | None, tick: int) -> SimulationError:
        exp = self.system.experiment
        if self.phase != "loop" and self.current is not None:
            component, function = self.current
            what = f"{function} did not return"
        else:
            what = "step did not finish"
        who = f"component {component}: " if component else ""
        return SimulationError(
            f"{who}{what} within experiment.step_timeout = "
            f"{exp.step_timeout:g} s of wall time (watchdog)",
            exp.time(tick),
        )

    def _cleanup(self, time: float, signals, stopping: bool):
        """Terminate and free every instance; nothing on one that returned fatal. Each call
        for at most ``step_timeout`` or ``signals.CLEANUP_TIMEOUT`` seconds (``stopping``: at
        most :data:`STOP_GRACE`). Returns the first error of ``fmi2Terminate``, an error for
        an abandoned call, or the ``Interrupted`` of a signal meanwhile (else None)."""
        exp = self.system.experiment
        limit = exp.step_timeout or bounds.CLEANUP_TIMEOUT
        if stopping:
            limit = min(limit, STOP_GRACE)
        calls = []
        for slave in self.slaves:
            if slave.dead or not slave.instantiated:
                continue
            slave.now = time
            calls.append((slave.name, "fmi2Terminate", slave.terminate))
            calls.append((slave.name, "fmi2FreeInstance", slave.free))
        if not calls:
            return None
        self.phase = "terminate"
        try:
            first = bounded_cleanup(calls, limit, signals)
        except Abandoned as stuck:
            self.phase = "terminate" if stuck.function == "fmi2Terminate" else "free"
            source = "experiment.step_timeout" if exp.step_timeout else "the cleanup timeout"
            return SimulationError(
                f"component {stuck.component}: {stuck.function} did not return within "
                f"{stuck.limit:g} s of wall time ({source}): instance abandoned",
                time,
            )
        except Interrupted as error:
            during = getattr(error, "during", None)
            if during is not None:
                self.phase = "terminate" if during[1] == "fmi2Terminate" else "free"
                error.args = (
                    f"{error} while component {during[0]} was in {during[1]}: instance abandoned",
                )
            return error
        return first

    def _reap(self, status: int, cause: int) -> None:
        """The :class:`Reaper`'s end of a run stuck in native code: flush what was recorded,
        report, ``hard_exit``."""
        exp = self.system.experiment
        if self.phase == "loop" or self.current is None:
            who, what = "", "a step did not finish"
        else:
            who, what = f"component {self.current[0]}: ", f"{self.current[1]} did not return"
        if cause == _ALARM:
            message = (
                f"{who}{what} within experiment.step_timeout = {exp.step_timeout:g} s of wall "
                f"time (watchdog) nor {STOP_GRACE:g} s later (hung in native code): process "
                "ended, instance abandoned"
            )
        else:
            name = signal.Signals(cause).name
            message = (
                f"interrupted by {name}; {who}{what} within {STOP_GRACE:g} s (hung in native "
                "code): process ended, instance abandoned"
            )
            self.info["signal"] = name
        rows = None
        if self.recorder is not None:
            try:
                self.recorder.close()
            except Exception:
                pass
            rows = self.recorder.count()
        self.info.update(
            status="failed" if cause == _ALARM else "interrupted",
            message=message,
            phase=self.phase,
            ticks_done=None,
            rows=rows,
            cleanup="abandoned",
        )
        try:
            if self.report is not None:
                self.report(self.info)
        except Exception:
            pass
        self.hard_exit(status, message)
