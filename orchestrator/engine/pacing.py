"""Real-time pacing: a manipulator that keeps simulated time at ``factor`` x the wall clock.

:class:`RealTime` (libcosim's real-time configuration, ecos's real-time factor) is asked
before every ``every`` ticks, ``every`` the ticks of :attr:`RealTime.period` seconds of wall
clock at the pace (2 ms: at a 1 ms step and factor 1, every second tick). It compares the
simulated time of the tick with the paced clock::

    due(tick) = wall0 + (time(tick) - time0) / factor + held

(``wall0``, ``time0`` at the first tick paced, ``held`` the wall seconds the run was held,
:meth:`RealTime.hold`: a paused live view) and sleeps until ``due`` when the run is ahead. A
run behind its pace is not slowed down: it runs flat out and catches up. Behind by more than
:attr:`RealTime.tolerance` (20 ms of simulated time) is an *episode*: how many, for how long
in all and at most, and the largest lag, with the simulated time it was reached at, are
reported in ``run.json`` (``info["realtime"]``, :meth:`RealTime.report`) and, as they
happen, to ``on_behind(state)`` (a command line's line on the terminal).

At the first tick paced it collects the garbage once and freezes what is left
(:func:`gc.freeze`: the FMUs, their buffers, the recorder; kept out of later collections) until
:meth:`RealTime.report` at the end. Otherwise the first full collection of the run scans
all of them: 35-40 ms of wall clock on paper.yaml, a second into the run, which a paced run
sees as a lag of as many milliseconds (``benchmarks/bench_realtime.py``).

A run that is not paced has no :class:`RealTime` among its manipulators and pays nothing.
"""

from __future__ import annotations

import gc
import time as clock

from .observers import Manipulator


class RealTime(Manipulator):
    """Paces a run at ``factor`` x real time (see the module docstring).

    ``on_behind(state)``: called when an episode behind begins (``state["behind"]`` True,
    ``state["lag"]`` the simulated seconds behind), about once a wall second while it lasts,
    and when it ends (``behind`` False, ``duration`` its wall seconds); ``now`` and ``sleep``:
    the clock and the wait (a test's own)."""

    #: Wall seconds between two comparisons with the clock.
    period = 0.002
    #: Simulated seconds behind the pace beyond which the run is reported behind.
    tolerance = 0.02

    def __init__(self, factor: float = 1.0, on_behind=None, now=clock.perf_counter,
                 sleep=clock.sleep):  # fmt: skip
        if not factor > 0.0 or factor == float("inf"):
            raise ValueError(f"real-time factor: expected a finite number > 0, got {factor}")
        self.factor = float(factor)
        self.on_behind = on_behind
        self.now = now
        self.sleep = sleep
        self.origin: tuple[float, float] | None = None  # (wall0, time0)
        self.held = 0.0
        self.lag = 0.0  # simulated seconds behind at the last comparison (0 when ahead)
        self.episode: float | None = None  # wall time the episode behind began
        self.told = 0.0  # wall time on_behind was last called
        self.episodes = 0
        self.behind_seconds = 0.0
        self.longest = 0.0
        self.max_lag = 0.0
        self.max_lag_at: float | None = None
        self.worst_after_first_second = 0.0
        self.frozen = False  # gc.freeze() done at the first tick, undone by report()

    def setup(self, run) -> None:
        self.time = run.time
        step = run.system.experiment.step
        self.every = max(1, int(self.period * self.factor / step))

    def next_tick(self, tick: int) -> int | None:
        return -(-tick // self.every) * self.every

    def hold(self, seconds: float) -> None:
        """The run was held ``seconds`` of wall time (paused): shift the pace by as much."""
        self.held += seconds

    def step_commencing(self, tick: int) -> None:
        now = self.now()
        simulated = self.time(tick)
        if self.origin is None:
            gc.collect()
            gc.freeze()
            self.frozen = True
            now = self.now()  # the pace starts after the collection
            self.origin = (now, simulated)
            return
        wall0, time0 = self.origin
        due = wall0 + (simulated - time0) / self.factor + self.held
        if due > now:
            self.sleep(due - now)
            self.lag = 0.0
            self._keeping_up(now)
            return
        lag = (now - due) * self.factor  # simulated seconds behind
        self.lag = lag
        if lag > self.max_lag:
            self.max_lag, self.max_lag_at = lag, simulated
        if simulated - time0 >= self.factor * 1.0:  # after the first wall second
            self.worst_after_first_second = max(self.worst_after_first_second, lag)
        if lag <= self.tolerance:
            self._keeping_up(now)
            return
        if self.episode is None:
            self.episode = now
            self.episodes += 1
            self._tell(now, {"behind": True, "lag": lag, "at": simulated})
        elif now - self.told >= 1.0:
            self._tell(now, {"behind": True, "lag": lag, "at": simulated,
                             "duration": now - self.episode})  # fmt: skip

    def _keeping_up(self, now: float) -> None:
        if self.episode is None:
            return
        duration = now - self.episode
        self.episode = None
        self.behind_seconds += duration
        self.longest = max(self.longest, duration)
        self.lag = 0.0
        self._tell(now, {"behind": False, "lag": 0.0, "duration": duration})

    def _tell(self, now: float, state: dict) -> None:
        self.told = now
        if self.on_behind is not None:
            self.on_behind(state)

    def summary(self) -> dict:
        """What :meth:`report` records: the factor, the tolerance, the episodes behind
        (count, wall seconds in all and at most, the one under way included) and the lag."""
        behind, longest = self.behind_seconds, self.longest
        if self.episode is not None:  # the run ended behind
            under_way = self.now() - self.episode
            behind, longest = behind + under_way, max(longest, under_way)
        return {
            "factor": self.factor,
            "tolerance": self.tolerance,
            "kept_up": self.episodes == 0,
            "episodes_behind": self.episodes,
            "seconds_behind": behind,
            "longest_behind": longest,
            "max_lag": self.max_lag,
            "max_lag_at": self.max_lag_at,
            "max_lag_after_first_second": self.worst_after_first_second,
            "held": self.held,
        }

    def report(self, info: dict) -> None:
        if self.frozen:  # what the run made at its start may be collected again
            gc.unfreeze()
            self.frozen = False
        info["realtime"] = self.summary()
