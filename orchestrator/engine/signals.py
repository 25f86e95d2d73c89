"""Stop signals, the step watchdog and the bounds on every FMI call, for the life of one run.

* SIGINT (Ctrl-C) and SIGTERM stop the run: while the handler is ``armed`` it raises
  :class:`orchestrator.errors.Interrupted` (a ``KeyboardInterrupt`` with ``exit_status`` 130 or
  143) once, and disarms itself; while the outputs are written it only marks the signal. It
  also catches a signal that lands inside a pythonfmu FMU's own Python code (which pythonfmu
  would otherwise turn into a fatal status). The execution re-arms it for the cleanup, so that
  a signal during ``fmi2Terminate``/``fmi2FreeInstance`` abandons the cleanup at once.
* The watchdog (``experiment.step_timeout``, wall seconds per base step and per lifecycle
  call): in the main thread an interval timer (``signal.setitimer``, SIGALRM) is armed before
  each tick and each instantiate/initialization call, so that a pythonfmu FMU hung in Python
  code (a loop, a sleep) is interrupted; elsewhere (a worker thread) the wall time is checked
  after the call returns. A native FMU hung in C code cannot be interrupted from Python: see
  :class:`Reaper`.
* :func:`bounded_cleanup`: ``fmi2Terminate`` and ``fmi2FreeInstance`` of every instance run in a
  helper thread while the main thread waits, each call for at most ``step_timeout`` or, without
  one, :data:`CLEANUP_TIMEOUT` seconds (:data:`STOP_GRACE` after a stop signal); a call that
  does not return in time (hung in Python or in C) is abandoned with its instance.
* :class:`Reaper` (the CLI only, main thread): a daemon thread that learns of every stop signal
  and watchdog alarm through ``signal.set_wakeup_fd`` (written by the C-level handler, even
  when the main thread is stuck in native code). If the main thread has not reached the
  outputs :data:`STOP_GRACE` seconds after the first one, or on a second stop signal, it calls
  ``hard_exit(status)``, which writes what it can and ends the process with
  :func:`end_process`.

Handlers are installed only in the main thread and restored at the end of the run.
"""

from __future__ import annotations

import os
import select
import signal
import sys
import threading
import time as clock

from ..errors import Interrupted

#: Wall seconds each ``fmi2Terminate``/``fmi2FreeInstance`` may take without ``step_timeout``.
CLEANUP_TIMEOUT = 10.0
#: The largest ``step_timeout`` [s] (a day: the timers and waits take no more than the
#: platform's time_t, and a longer watchdog is none).
MAX_STEP_TIMEOUT = 86400.0
#: Wall seconds the run has to end after a stop signal or a watchdog alarm (CLI: then
#: ``os._exit``); also the bound of each cleanup call after a stop signal.
STOP_GRACE = 2.0

_ALARM = getattr(signal, "SIGALRM", None)
_STOPS = (signal.SIGINT, signal.SIGTERM)


#: The signals a run handles; :func:`deferred` holds them back around a write.
HANDLED = (signal.SIGINT, signal.SIGTERM, getattr(signal, "SIGALRM", signal.SIGINT))


class deferred:  # noqa: N801 - a context manager used like a function
    """Hold back the run's signals in this thread for the ``with`` block (a write of rows and
    its bookkeeping), so that a handler that raises never lands between them: a signal that
    arrives meanwhile is delivered, and handled, when the block ends."""

    def __enter__(self):
        self.previous = None
        if hasattr(signal, "pthread_sigmask"):
            self.previous = signal.pthread_sigmask(signal.SIG_BLOCK, HANDLED)
        return self

    def __exit__(self, *exc):
        if self.previous is not None:
            signal.pthread_sigmask(signal.SIG_SETMASK, self.previous)
        return False


class StepTimeout(BaseException):
    """Raised by the watchdog (a BaseException: not caught by FMU code)."""


class Signals:
    """SIGINT/SIGTERM (and the watchdog's SIGALRM) handlers; ``received`` is the first stop
    signal, ``armed`` whether a handler raises (it raises once, then disarms itself)."""

    def __init__(self, step_timeout: float | None):
        self.received: int | None = None
        self.timed_out = False
        self.armed = False
        self.previous: dict = {}
        self.main = threading.current_thread() is threading.main_thread()
        wanted = list(_STOPS)
        if step_timeout is not None and hasattr(signal, "setitimer"):
            wanted.append(_ALARM)
        if self.main:
            for signum in wanted:
                self.previous[signum] = signal.signal(signum, self._handle)
        self.alarm = self.main and _ALARM in self.previous
        self.watchdog = None if step_timeout is None else Watchdog(step_timeout, self.alarm)

    def _handle(self, signum, frame):
        if signum == _ALARM:
            if self.armed and not self.timed_out:
                self.timed_out = True
                raise StepTimeout()
            return
        self.received = self.received or signum
        if self.armed:
            self.armed = False
            raise Interrupted(signum)

    def restore(self) -> None:
        self.armed = False
        if self.alarm:
            signal.setitimer(signal.ITIMER_REAL, 0.0)
        for signum, handler in self.previous.items():
            signal.signal(signum, handler)
        self.previous = {}


class Watchdog:
    """``start()`` before a tick and ``stop()`` after it raise :class:`StepTimeout` when the
    tick took longer than ``limit`` wall seconds (by SIGALRM when ``alarm``, else by
    measuring)."""

    def __init__(self, limit: float, alarm: bool):
        self.limit = limit
        self.alarm = alarm
        self.started = 0.0

    def start(self) -> None:
        if self.alarm:
            signal.setitimer(signal.ITIMER_REAL, self.limit)
        else:
            self.started = clock.perf_counter()

    def stop(self) -> None:
        if self.alarm:
            signal.setitimer(signal.ITIMER_REAL, 0.0)
        elif clock.perf_counter() - self.started > self.limit:
            raise StepTimeout()


class Abandoned(Exception):
    """A cleanup call that did not return in time: ``component``, ``function``, ``limit``."""

    def __init__(self, component: str, function: str, limit: float):
        super().__init__(component, function, limit)
        self.component, self.function, self.limit = component, function, limit


def bounded_cleanup(calls, limit: float, signals: Signals | None = None):
    """Run ``calls`` (``(component, function, call)``) in order in a daemon thread, each for
    at most ``limit`` wall seconds. Returns the first :class:`CosimError` a call raised
    (others are ignored); raises :class:`Abandoned` for a call that did not return in time and
    ``Interrupted`` for a stop signal meanwhile (``signals`` given: armed); either way the
    calls left are not made and the hung instance is abandoned (the ``Interrupted`` gets
    ``during``: the ``(component, function)`` that was running, or None)."""
    from ..errors import CosimError

    state = {"current": None, "since": clock.monotonic(), "first": None}
    done = threading.Event()

    def work():
        try:
            for component, function, call in calls:
                state["current"] = (component, function)
                state["since"] = clock.monotonic()
                try:
                    call()
                except CosimError as error:
                    state["first"] = state["first"] or error
                except Exception:
                    pass
            state["current"] = None
        finally:
            done.set()

    worker = threading.Thread(target=work, name="cosim-cleanup", daemon=True)
    worker.start()
    if signals is not None:
        signals.armed = signals.main
    try:
        while not done.wait(0.05):
            current = state["current"]
            if current is not None and clock.monotonic() - state["since"] > limit:
                raise Abandoned(current[0], current[1], limit)
    except Interrupted as error:
        error.during = state["current"]
        raise
    finally:
        if signals is not None:
            signals.armed = False
    return state["first"]


class Reaper:
    """The last resort of the CLI (see the module docstring): ``hard_exit(status, cause)`` is
    called from a daemon thread when the run has not reached its outputs (``reached()``)
    ``grace`` seconds after the first stop signal or watchdog alarm, or at once on a second
    stop signal. ``cause`` is the signal number (SIGALRM: the watchdog)."""

    def __init__(self, hard_exit, grace: float = STOP_GRACE):
        self.hard_exit = hard_exit
        self.grace = grace
        self.active = False
        if threading.current_thread() is not threading.main_thread():
            return
        self._read, self._write = os.pipe()
        os.set_blocking(self._read, False)
        os.set_blocking(self._write, False)
        try:
            self._previous = signal.set_wakeup_fd(self._write, warn_on_full_buffer=False)
        except ValueError:
            os.close(self._read)
            os.close(self._write)
            return
        self.active = True
        self._thread = threading.Thread(target=self._watch, name="cosim-reaper", daemon=True)
        self._thread.start()

    def _watch(self) -> None:
        deadline = None
        cause = None
        stops = 0
        while self.active:
            timeout = None if deadline is None else max(0.0, deadline - clock.monotonic())
            ready, _, _ = select.select([self._read], [], [], timeout)
            if not self.active:
                return
            if ready:
                try:
                    data = os.read(self._read, 64)
                except BlockingIOError:
                    continue
                for signum in data:
                    if signum in _STOPS:
                        stops += 1
                        cause = signum if cause in (None, _ALARM) else cause
                        if stops >= 2:
                            self._exit(cause)
                            return
                    elif signum != _ALARM:
                        continue
                    cause = cause or signum
                    if deadline is None:
                        deadline = clock.monotonic() + self.grace
            elif deadline is not None and clock.monotonic() >= deadline:
                self._exit(cause)
                return

    def _exit(self, cause: int) -> None:
        if self.active:
            self.hard_exit(1 if cause == _ALARM else 128 + cause, cause)

    def reached(self) -> None:
        """The outputs are written: from here the cleanup bounds itself."""
        if not self.active:
            return
        self.active = False
        signal.set_wakeup_fd(self._previous)
        os.write(self._write, b"\0")  # wake the thread up: it ends
        self._thread.join(1.0)
        os.close(self._read)
        os.close(self._write)


class stop_signals:  # noqa: N801 - a context manager used like a function
    """SIGINT and SIGTERM raise :class:`Interrupted` (130, 143) in the ``with`` block, also
    when the process inherited them ignored (a background job of a shell ignores SIGINT):
    a command's work outside a run (figures, a sweep) ends on a signal as a run does. In
    the main thread only; the previous handlers come back at the end."""

    def __enter__(self):
        self.previous = {}
        if threading.current_thread() is threading.main_thread():
            for signum in _STOPS:
                self.previous[signum] = signal.signal(signum, self._raise)
        return self

    @staticmethod
    def _raise(signum, frame):
        raise Interrupted(signum)

    def __exit__(self, *exc):
        for signum, handler in self.previous.items():
            signal.signal(signum, handler)
        return False


def end_process(status: int) -> None:
    """End the process now with exit ``status``, from any thread: the last step of a
    ``hard_exit`` when the main thread is stuck in an FMU's native code (which no exception
    and no ``sys.exit`` can leave, and whose instance no exit handler may touch).

    What the process owes before it goes is done first: the archives' extraction folder is
    removed (:func:`orchestrator.fmi.archive.remove_all`) and ``sys.stdout`` and
    ``sys.stderr`` are flushed; then ``os._exit`` ends it without running the interpreter's
    or the C library's exit handlers (those of a pythonfmu library would touch the instance
    the main thread is stuck in)."""
    from ..fmi.archive import remove_all

    try:
        remove_all()
    finally:
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except Exception:  # noqa: BLE001 - ending the process: nothing more to do
                pass
        os._exit(status)
