"""The master's extension points (docs/extending.md): a user's observers and manipulators,
the defaults replaced, an algorithm added in one place. The documented examples are run as
they are written: their code is taken from the page."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from orchestrator.config import load
from orchestrator.engine.algorithm import ALGORITHMS, GaussSeidel
from orchestrator.engine.execution import Execution, step_ticks
from orchestrator.engine.observers import Manipulator, Observer
from orchestrator.errors import SimulationError, ValidationError
from orchestrator.simulation import simulate
from tests.test_master import chain

DOC = Path(__file__).resolve().parents[1] / "docs" / "extending.md"


def documented() -> dict:
    """The names the Python blocks of docs/extending.md define, run in order."""
    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S)
    assert len(blocks) == 2
    namespace: dict = {}
    exec(compile("".join(blocks), str(DOC), "exec"), namespace)  # noqa: S102 - our own doc
    return namespace


def read_every_tick(path: Path):
    lines = path.read_text().splitlines()
    times, values = zip(*(map(float, line.split(",")) for line in lines[1:]))
    return lines[0], np.array(times), np.array(values)


def test_the_documented_observer_and_manipulator(test_fmus, tmp_path):
    doc = documented()
    system = load(chain(test_fmus, stop=0.01))
    written = tmp_path / "gain_y.csv"
    result, info = simulate(
        system,
        observers=[doc["EveryTick"]("gain.y", written)],
        manipulators=[doc["StuckInput"]("gain.u", 0.0, 0.004, 0.007)],
    )
    assert info["status"] == "completed"
    header, times, values = read_every_tick(written)
    assert header == "time,gain.y"
    assert np.array_equal(times, result["time"]) and len(times) == 11  # every tick, exactly
    assert np.array_equal(values, result["gain.y"])
    # the gain's input held at 0 over the steps from 4 to 7 ms, then its connection again
    stuck = (result["time"] > 0.0045) & (result["time"] < 0.0075)
    assert np.array_equal(values[stuck], [0.0, 0.0, 0.0])
    assert np.allclose(values[~stuck], 2 * result["src.y"][~stuck])
    plain, _ = simulate(system)
    assert np.array_equal(plain["gain.y"][~stuck], result["gain.y"][~stuck])


def test_quadtrack_simulate_forwards_them(test_fmus, tmp_path):
    from quadtrack import load as project_load
    from quadtrack import simulate as project_simulate

    doc = documented()
    written = tmp_path / "src_y.csv"
    result, _ = project_simulate(
        project_load(chain(test_fmus)), observers=[doc["EveryTick"]("src.y", written)],
        manipulators=[doc["StuckInput"]("gain.u", 5.0, 0.002, 0.003)],
    )  # fmt: skip
    assert np.array_equal(read_every_tick(written)[2], result["src.y"])
    assert result["gain.y"][3] == 10.0  # 2 * 5 after the step from 2 ms


def test_the_recorder_and_the_event_scheduler_can_be_replaced(test_fmus, tmp_path):
    """Execution runs what it is given: without the defaults no row is recorded and the
    config's events do nothing; the user's observer still sees every tick."""
    data = chain(test_fmus, stop=0.006, events=[{"at": 0.002, "set": {"gain.k": 10.0}}])
    system = load(data)
    written = tmp_path / "gain_y.csv"
    info = Execution(system, observers=[documented()["EveryTick"]("gain.y", written)]).run()
    assert info["status"] == "completed" and "rows" not in info
    _header, times, values = read_every_tick(written)
    assert np.allclose(values, 2 * times)  # k stayed 2
    with_events, _ = simulate(system)
    assert with_events["gain.y"][-1] == pytest.approx(10 * 0.006)
    assert Execution(system).run()["status"] == "completed"  # nothing observed at all


class Calls(Observer):
    def __init__(self, interval):
        self.interval = interval
        self.seen = []

    def step_complete(self, tick):
        self.seen.append(tick)


class Twice(Manipulator):
    """Acts before ticks 5 and 8; counts how often it is asked."""

    def __init__(self):
        self.asked, self.acted = [], []

    def next_tick(self, tick):
        self.asked.append(tick)
        return next((k for k in (5, 8) if k >= tick), None)

    def step_commencing(self, tick):
        self.acted.append(tick)


def test_observers_and_manipulators_are_called_only_when_due():
    stepped = []
    every3, never = Calls(3), Calls(None)
    twice = Twice()
    assert step_ticks(stepped.append, 10, [every3, never], [twice], None) == 10
    assert stepped == list(range(10))
    assert every3.seen == [3, 6, 9] and never.seen == []
    assert twice.acted == [5, 8] and twice.asked == [0, 6, 9]  # asked after acting only
    assert step_ticks(stepped.append, 3, [], [], None) == 3  # nobody to call


def test_observers_due_together_are_called_in_the_order_given_up_to_the_stop_tick():
    order = []

    class Named(Observer):
        def __init__(self, name, interval):
            self.name, self.interval = name, interval

        def step_complete(self, tick):
            order.append((tick, self.name))

    step_ticks(lambda k: None, 10, [Named("b", 5), Named("a", 2)], [], None)
    assert order == [(2, "a"), (4, "a"), (5, "b"), (6, "a"), (8, "a"), (10, "b"), (10, "a")]


def test_an_observer_that_raises_fails_the_run_with_the_rows_kept(test_fmus):
    class Boom(Observer):
        interval = 1

        def step_complete(self, tick):
            if tick == 3:
                raise ValueError("boom")

    with pytest.raises(SimulationError, match=r"ValueError: boom \(at t = 0.003 s\)") as error:
        simulate(load(chain(test_fmus)), observers=[Boom()])
    assert len(error.value.result) == 4 and error.value.info["phase"] == "loop"


class Backwards(GaussSeidel):
    """Gauss-Seidel in the reverse of the declaration order (sinks first)."""

    name = "backwards"

    @staticmethod
    def order(names, edges):
        return list(reversed(names))


def test_an_algorithm_is_added_in_one_place(test_fmus, monkeypatch):
    data = chain(test_fmus, algorithm="backwards")
    with pytest.raises(ValidationError, match="expected one of gauss-seidel, jacobi"):
        load(data)
    monkeypatch.setitem(ALGORITHMS, Backwards.name, Backwards)
    result, info = simulate(load(data))
    assert info["order"] == ["gain", "src"]
    t = result["time"]
    assert np.allclose(result["gain.y"][1:], 2 * (t[1:] - 0.001))  # the gain a step behind
