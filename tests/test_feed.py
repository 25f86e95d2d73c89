"""The streaming observer (orchestrator/engine/feed.py): the rows a listener gets, its pause,
a listener that goes away, and runs without an end (stop: .inf, streaming-only)."""

from __future__ import annotations

import json
import signal
import socket
import threading

import numpy as np
import pytest

from orchestrator.config import load
from orchestrator.config.checks import MAX_TICKS
from orchestrator.engine import native
from orchestrator.engine.feed import (
    COMMAND,
    HELLO,
    ROWS,
    STATUS,
    Feed,
    FrameReader,
    json_frame,
    parse_rows,
)
from orchestrator.engine.observers import Manipulator
from orchestrator.engine.recorder import ResultRows, holds_result
from orchestrator.errors import ConfigError, Interrupted
from orchestrator.simulation import simulate
from tests.test_master import chain

#: Both tick loops: the compiled one steps the ticks between the feed's rows in C.
LOOPS = ["python", pytest.param("compiled", marks=pytest.mark.skipif(
    native._tickloop is None, reason=native.MISSING or "built"))]  # fmt: skip


class Listener(threading.Thread):
    """Reads every frame of the feed; ``on_frame(kind, value, send)`` may answer."""

    def __init__(self, sock: socket.socket, on_frame=None):
        super().__init__(daemon=True)
        self.sock, self.on_frame = sock, on_frame
        self.frames: list = []

    def send(self, value: dict) -> None:
        self.sock.sendall(json_frame(COMMAND, value))

    def run(self) -> None:
        reader = FrameReader()
        while data := self.sock.recv(65536):
            for kind, payload in reader.feed(data):
                value = parse_rows(payload) if kind == ROWS else json.loads(payload)
                self.frames.append((kind, value))
                if self.on_frame is not None:
                    self.on_frame(kind, value, self.send)

    def rows(self) -> np.ndarray:
        return np.vstack([block for kind, (meta, block) in self._rows()])

    def _rows(self):
        return [(k, v) for k, v in self.frames if k == ROWS]


def feed_run(test_fmus, on_frame=None, stop=0.5, close_listener=False, loop=None, **options):
    ours, theirs = socket.socketpair()
    listener = Listener(theirs, on_frame)
    listener.start()
    if close_listener:
        theirs.shutdown(socket.SHUT_RDWR)
    feed = Feed(ours, **options)
    system = load(chain(test_fmus, stop=stop, record={"interval": 0.01,
                                                       "variables": ["src.y", "gain.y"]}))
    result, info = simulate(system, observers=[feed], loop=loop)
    assert loop is None or info["loop"].startswith(loop)
    ours.close()
    listener.join(timeout=10)
    assert not listener.is_alive()
    return result, info, listener, feed


@pytest.mark.parametrize("loop", LOOPS)
def test_the_listener_gets_the_recorded_rows(test_fmus, loop):
    result, _info, listener, _feed = feed_run(test_fmus, sample=0.02, hello={"who": "test"},
                                              loop=loop)  # fmt: skip
    kind, hello = listener.frames[0]
    assert kind == HELLO and hello["who"] == "test"
    assert hello["names"] == ["time", "src.y", "gain.y"] and hello["sample"] == 0.02
    rows = listener.rows()
    # every second recorded row (20 ms), from the initialization to the end: the recorder's
    assert np.array_equal(rows[:, 0], result["time"][::2])
    assert np.array_equal(rows[:, 1], result["src.y"][::2])
    assert np.array_equal(rows[:, 2], result["gain.y"][::2])
    states = [v["state"] for k, v in listener.frames if k == STATUS and "state" in v]
    assert states == ["ended"]
    records = [v["record"] for k, v in listener.frames if k == STATUS and "record" in v]
    assert records and records[-1]["status"] == "completed"


@pytest.mark.parametrize("loop", LOOPS)
def test_a_pause_holds_the_run_until_resumed(test_fmus, loop):
    seen = {"rows": 0}

    def on_frame(kind, value, send):
        if kind == ROWS:
            seen["rows"] += 1
            if seen["rows"] == 1:
                send({"command": "pause"})
        elif kind == STATUS and value.get("state") == "paused":
            seen["paused_at_rows"] = seen["rows"]
            send({"command": "resume"})

    held = []
    _result, info, listener, feed = feed_run(test_fmus, on_frame, stop=2.0, period=0.0,
                                             on_hold=held.append, loop=loop)  # fmt: skip
    states = [v["state"] for k, v in listener.frames if k == STATUS and "state" in v]
    assert states == ["paused", "running", "ended"]
    assert len(held) == 1 and held[0] >= 0 and feed.paused_seconds == held[0]
    assert info["live"]["paused_seconds"] == held[0]
    # no rows came while the run was held: the rows before and after join up
    rows = listener.rows()
    assert np.all(np.diff(rows[:, 0]) > 0) and rows[-1, 0] == pytest.approx(2.0)


def test_a_listener_that_goes_away_ends_the_feed_not_the_run(test_fmus):
    result, info, _listener, feed = feed_run(test_fmus, close_listener=True, stop=1.0,
                                             period=0.0)  # fmt: skip
    assert info["status"] == "completed" and len(result) == 101
    assert feed.sock is None


def test_a_listener_behind_gets_a_coarser_series(test_fmus):
    # a block of 8 rows that is never sent (the period is longer than the run): thinned
    _result, _info, listener, feed = feed_run(test_fmus, capacity=8, period=1e9, sample=0.01)
    assert feed.thinned > 0
    rows = listener.rows()
    assert len(rows) <= 8 and np.all(np.diff(rows[:, 0]) > 0)
    assert rows[-1, 0] == pytest.approx(0.5)


# -- runs without an end --------------------------------------------------------------------


class StopAt(Manipulator):
    """A stop signal at ``tick`` (what Ctrl-C does to the loop)."""

    def __init__(self, tick):
        self.tick = tick

    def next_tick(self, tick):
        return self.tick if tick <= self.tick else None

    def step_commencing(self, tick):
        raise Interrupted(signal.SIGINT)


def test_an_endless_run_is_streamed_only_and_ends_on_a_signal(test_fmus, tmp_path):
    system = load(chain(test_fmus, stop=float("inf")))
    exp = system.experiment
    assert exp.endless and exp.ticks == MAX_TICKS and exp.stop_time is None
    assert not holds_result(system)
    with pytest.raises(ConfigError, match="without an end .* output folder"):
        simulate(system)
    with pytest.raises(KeyboardInterrupt) as caught:
        simulate(system, out=tmp_path, manipulators=[StopAt(250)])
    assert caught.value.result is None  # nothing held in memory, nothing read back
    assert caught.value.outputs["result.csv"] == 251  # tick 0 to 250 at 1 ms
    record = json.loads((tmp_path / "run.json").read_text())
    assert record["status"] == "interrupted" and record["experiment"]["endless"] is True
    assert record["experiment"]["stop"] is None
    assert len((tmp_path / "result.csv").read_text().splitlines()) == 1 + 251


def test_a_streaming_only_block_is_one_simulated_second(tmp_path):
    rows = ResultRows([], [], 10**12, 1, 0.0, 1e-3, stream=tmp_path / "r.csv")
    assert rows.data.shape == (1000, 1)  # not 10**12 rows
    rows.close()
    paced = ResultRows([], [], 10**12, 1, 0.0, 1e-3, stream=tmp_path / "p.csv", block=0.1)
    assert paced.data.shape == (100, 1)
    paced.close()
