"""Real-time pacing (orchestrator/engine/pacing.py) on a clock of the test's own: the run's
work and the pacing's sleeps advance it, so every number is exact and no test waits."""

from __future__ import annotations

import json

import pytest

from orchestrator.config import load
from orchestrator.engine import native
from orchestrator.engine.observers import Observer
from orchestrator.engine.pacing import RealTime
from orchestrator.simulation import simulate
from tests.test_master import chain


class Clock:
    """A wall clock that moves only when told: ``cost`` seconds per base step (the run's
    work, :class:`Work`) and the pacing's sleeps."""

    def __init__(self):
        self.t = 100.0
        self.slept = 0.0

    def now(self) -> float:
        return self.t

    def sleep(self, seconds: float) -> None:
        assert seconds > 0
        self.slept += seconds
        self.t += seconds


class Work(Observer):
    """Each base step costs ``cost(tick)`` wall seconds of the test's clock."""

    interval = 1

    def __init__(self, clock: Clock, cost):
        self.clock, self.cost = clock, cost

    def step_complete(self, tick: int) -> None:
        self.clock.t += self.cost(tick)


class Compared(RealTime):
    """The pacing, and the ticks at which it compared the clock."""

    def __init__(self, *arguments, **options):
        super().__init__(*arguments, **options)
        self.ticks: list[int] = []

    def step_commencing(self, tick: int) -> None:
        self.ticks.append(tick)
        super().step_commencing(tick)


def paced(
    test_fmus, factor, cost, stop=0.4, tmp_path=None, extra=(), work_every=1, loop=None, clock=None
):
    """The chain paced on the test's clock; each ``work_every`` ticks cost ``cost(tick)`` per
    tick at once (more than 1, with rows recorded every 10 ticks: the compiled loop steps the
    ticks between in C; ``clock``: the test's clock, a new one by default)."""
    clock = clock or Clock()
    told = []
    pacer = Compared(factor, on_behind=told.append, now=clock.now, sleep=clock.sleep)
    record = {"interval": 0.01, "variables": ["src.y", "gain.y"]} if work_every > 1 else None
    system = load(chain(test_fmus, stop=stop, **({"record": record} if record else {})))
    work = Work(clock, lambda k: work_every * cost(k))
    work.interval = work_every
    started = clock.t
    _result, info = simulate(system, out=tmp_path, observers=[work, *extra],
                             manipulators=[pacer], loop=loop)  # fmt: skip
    return pacer, clock.t - started, told, info


@pytest.mark.parametrize("factor", [1.0, 4.0])
def test_a_fast_run_is_held_to_the_pace(test_fmus, factor):
    # each 1 ms step costs 0.1 ms: without the pacing 0.4 s take 0.04 s of wall clock
    pacer, wall, told, _info = paced(test_fmus, factor, lambda k: 1e-4)
    assert pacer.every == max(1, int(RealTime.period * factor / 1e-3))
    # the last pacing is at the last multiple of ``every`` before the stop: the wall clock
    # then is that tick's time over the factor, and the ticks after it cost their work
    last = (400 - 1) // pacer.every * pacer.every
    assert wall == pytest.approx(last * 1e-3 / factor + (400 - last) * 1e-4, abs=1e-9)
    summary = pacer.summary()
    assert summary["kept_up"] and summary["episodes_behind"] == 0 and not told
    assert summary["max_lag"] == 0.0


@pytest.mark.skipif(native._tickloop is None, reason=native.MISSING or "built")
@pytest.mark.parametrize("factor", [1.0, 4.0])
def test_the_compiled_loop_paces_at_the_same_ticks_as_the_python_loop(test_fmus, factor):
    # the work falls every 5 ticks, the pacing every 2 (factor 1) or 8 (factor 4): the
    # compiled loop returns to Python at each, and steps the 1 to 4 ticks between in C
    runs = {loop: paced(test_fmus, factor, lambda k: 1e-4, work_every=5, loop=loop)
            for loop in ("python", "compiled")}  # fmt: skip
    (python, python_wall, _, python_info), (compiled, wall, told, info) = runs.values()
    assert python_info["loop"].startswith("python") and info["loop"].startswith("compiled")
    assert compiled.ticks == python.ticks == list(range(0, 400, compiled.every))
    assert wall == python_wall and compiled.summary() == python.summary()
    assert compiled.summary()["kept_up"] and not told
    # held to the pace: the last comparison's tick over the factor, then the work after it
    last = compiled.ticks[-1]
    assert wall == pytest.approx(last * 1e-3 / factor + (400 - last) * 1e-4, abs=6e-4)


def test_a_slow_run_is_reported_behind_and_not_slowed(test_fmus):
    # each step costs 2 ms at factor 1: it falls behind by 1 ms per simulated ms
    pacer, wall, told, _info = paced(test_fmus, 1.0, lambda k: 2e-3)
    assert wall == pytest.approx(400 * 2e-3)  # never slept: flat out
    summary = pacer.summary()
    assert not summary["kept_up"] and summary["episodes_behind"] == 1
    # behind beyond the 20 ms tolerance from about 20 ms of simulated time on
    assert summary["max_lag"] == pytest.approx(0.398, abs=2e-3)
    assert summary["max_lag_at"] == pytest.approx(0.398, abs=2e-3)
    assert summary["seconds_behind"] == pytest.approx(wall - 0.04, abs=0.01)
    assert told[0]["behind"] and told[0]["lag"] > RealTime.tolerance


def test_a_run_that_catches_up_ends_its_episode(test_fmus):
    # slow for the first 50 steps (5 ms each), then nearly free: it catches up
    pacer, _wall, told, _info = paced(test_fmus, 1.0, lambda k: 5e-3 if k <= 50 else 1e-5)
    summary = pacer.summary()
    assert summary["kept_up"] is False and summary["episodes_behind"] == 1
    assert told[-1]["behind"] is False and told[-1]["duration"] > 0
    assert pacer.lag <= RealTime.tolerance  # back on the pace at the end
    assert summary["max_lag"] == pytest.approx(0.2, abs=0.01)  # 50 steps of 4 ms too many


def test_a_hold_shifts_the_pace(test_fmus):
    clock_jump = []

    class Pause(Observer):  # the run held 0.5 s of wall clock at 0.2 s (a live view's pause)
        interval = 200

        def __init__(self):
            self.pacer = None

        def step_complete(self, tick):
            if tick == 200:
                clock_jump.append(tick)
                self.clock.t += 0.5
                self.pacer.hold(0.5)

    pause = Pause()
    clock = Clock()
    pause.clock = clock
    pacer = RealTime(1.0, now=clock.now, sleep=clock.sleep)
    pause.pacer = pacer
    system = load(chain(test_fmus, stop=0.4))
    simulate(system, observers=[Work(clock, lambda k: 1e-4), pause], manipulators=[pacer])
    assert clock_jump == [200]
    assert pacer.summary()["kept_up"] and pacer.summary()["held"] == 0.5


def test_the_pacing_is_in_run_json(test_fmus, tmp_path):
    pacer, _wall, _told, info = paced(test_fmus, 2.0, lambda k: 1e-4, tmp_path=tmp_path)
    record = json.loads((tmp_path / "run.json").read_text())
    assert record["realtime"]["factor"] == 2.0 and record["realtime"]["kept_up"] is True
    assert info["realtime"] == pacer.summary() or info["realtime"]["factor"] == 2.0


@pytest.mark.parametrize("factor", [0.0, -1.0, float("inf"), float("nan")])
def test_a_factor_must_be_finite_and_positive(factor):
    with pytest.raises(ValueError, match="real-time factor"):
        RealTime(factor)


def test_what_the_run_made_before_its_first_paced_tick_is_frozen_until_its_end(test_fmus):
    """A full collection during a paced run would scan every object of its start (35-40 ms
    on paper.yaml): they are frozen out of the collections from the first paced tick, and
    given back to them when the run reports."""
    import gc

    class Frozen(Observer):  # what the collector holds out while the run goes
        interval = 10

        def __init__(self):
            self.counts = []

        def step_complete(self, tick):
            self.counts.append(gc.get_freeze_count())

    frozen = Frozen()
    before = gc.get_freeze_count()
    paced(test_fmus, 1.0, lambda k: 1e-4, extra=[frozen])
    assert frozen.counts and min(frozen.counts) > before + 1000  # the FMUs, the master
    assert gc.get_freeze_count() == before  # unfrozen at the end


def test_the_pace_starts_after_the_collection(test_fmus, monkeypatch):
    """The first paced tick's collection takes wall time (35-40 ms on paper.yaml): the pace
    counts from its end, so that the run does not start that far behind."""
    import orchestrator.engine.pacing as pacing

    clock, collect = Clock(), pacing.gc.collect

    def slow_collect():  # the collection costs 50 ms of the test's clock
        clock.t += 0.05
        return collect()

    monkeypatch.setattr(pacing.gc, "collect", slow_collect)
    pacer, _wall, told, _info = paced(test_fmus, 1.0, lambda k: 1e-4, clock=clock)
    assert pacer.episodes == 0 and pacer.max_lag == 0.0, (pacer.summary(), told)
