"""A streaming observer: the recorded variables of a run, decimated, sent to a listener on a
socket as the run goes (a live view in another process), and the pause it asks for.

:class:`Feed` reads the rows the recorder reads (the same batched gets and numpy views of
:mod:`orchestrator.engine.plan`, after ``run.refresh``), one every ``sample`` simulated
seconds (a whole number of recorded rows), into a preallocated block, and sends the block
at most every ``period`` wall seconds as one frame on a non-blocking socket. The run never
waits for the listener: what the socket does not take at once waits in a buffer, and while
it waits the block keeps filling; a full block is thinned to every other row (the listener
gets a coarser series, the run its full speed). A listener that goes away ends the feed,
not the run.

Frames (:func:`frame`, :class:`FrameReader`): a 5-byte header (payload length, big-endian
``uint32``; kind, one byte) and the payload:

* ``H`` hello (JSON): ``names`` (``time`` then ``component.variable``), ``units``,
  ``types``, ``start``, ``stop`` (None without an end), ``step``, ``sample`` and what the
  caller adds (``hello=``);
* ``R`` rows: a ``uint32`` length and JSON (``wall``: ``time.monotonic()`` of the send,
  ``rows``, ``columns``, and what ``status()`` returns), then ``rows x columns`` float64;
* ``S`` status (JSON): ``{"state": "paused" | "running" | "ended", ...}``; ``{"record":
  info}`` with the run's record (:meth:`Feed.report`);
* ``C`` a command from the listener (JSON): ``{"command": "pause" | "resume"}``.

Pause: a ``pause`` command holds the run in :meth:`Feed.step_complete` (waiting on the
socket, so a stop signal still ends it) until ``resume``, or until the listener goes away;
then ``on_hold(seconds)`` (a real-time pacing's :meth:`~orchestrator.engine.pacing.RealTime.
hold`). Its cost when nobody listens: the copy of one row every ``sample``.
"""

from __future__ import annotations

import json
import select
import socket
import struct
import time as clock

import numpy as np

from .observers import Observer

HEADER = struct.Struct(">IB")
LENGTH = struct.Struct(">I")
HELLO, ROWS, STATUS, COMMAND = b"H", b"R", b"S", b"C"
#: Bytes a frame may have (a listener refuses a larger one).
MAX_FRAME = 64 * 2**20


def frame(kind: bytes, payload: bytes) -> bytes:
    """One frame: header and payload."""
    return HEADER.pack(len(payload), kind[0]) + payload


def json_frame(kind: bytes, value) -> bytes:
    return frame(kind, json.dumps(value, allow_nan=False, default=str).encode())


def rows_frame(meta: dict, block: np.ndarray) -> bytes:
    """A rows frame of the float64 2-D ``block`` with ``meta`` (JSON)."""
    text = json.dumps({**meta, "rows": block.shape[0], "columns": block.shape[1]}).encode()
    return frame(ROWS, LENGTH.pack(len(text)) + text + np.ascontiguousarray(block).tobytes())


def parse_rows(payload: bytes) -> tuple[dict, np.ndarray]:
    """``(meta, block)`` of a rows frame's payload."""
    (size,) = LENGTH.unpack_from(payload)
    meta = json.loads(payload[4 : 4 + size])
    data = np.frombuffer(payload, dtype=np.float64, offset=4 + size)
    return meta, data.reshape(int(meta["rows"]), int(meta["columns"]))


class FrameReader:
    """Splits bytes received into frames: ``feed(data)`` returns the ``(kind, payload)``
    completed; a frame over :data:`MAX_FRAME` raises ``ValueError``."""

    def __init__(self):
        self.buffer = bytearray()

    def feed(self, data: bytes) -> list[tuple[bytes, bytes]]:
        self.buffer += data
        out = []
        while len(self.buffer) >= HEADER.size:
            size, kind = HEADER.unpack_from(self.buffer)
            if size > MAX_FRAME:
                raise ValueError(f"frame of {size} bytes, over {MAX_FRAME}")
            end = HEADER.size + size
            if len(self.buffer) < end:
                break
            out.append((bytes([kind]), bytes(self.buffer[HEADER.size : end])))
            del self.buffer[:end]
        return out


class Feed(Observer):
    """Streams the run's recorded variables to ``sock`` (see the module docstring).

    ``sample``: simulated seconds between rows (rounded to whole recorded rows, at least
    one); ``period``: wall seconds between frames; ``capacity``: rows a block holds;
    ``hello``: entries added to the hello frame; ``status()``: entries added to each rows
    frame (the pacing's lag, say); ``on_hold(seconds)``: after a pause."""

    def __init__(self, sock: socket.socket, sample: float = 0.02, period: float = 0.05,
                 capacity: int = 2048, hello=None, status=None, on_hold=None):  # fmt: skip
        self.sock = sock
        self.sample = sample
        self.period = period
        self.capacity = capacity
        self.hello = dict(hello or {})
        self.status = status
        self.on_hold = on_hold
        self.pending = b""  # bytes the socket has not taken yet
        self.commands = FrameReader()
        self.paused_seconds = 0.0
        self.thinned = 0  # how often a full block was thinned

    def setup(self, run) -> None:
        system, exp = run.system, run.system.experiment
        self.refresh = run.refresh
        self.time = run.time
        self.slices = list(run.plan.slices)
        columns = list(run.plan.columns)
        self.interval = system.record_every * max(
            1, round(self.sample / (system.record_every * exp.step))
        )
        self.block = np.zeros((self.capacity, 1 + len(columns)))
        self.rows = 0
        self.last = clock.monotonic()
        self.sock.setblocking(False)
        hello = {
            "names": ["time", *(v.full for v in columns)],
            "units": ["s", *(v.unit for v in columns)],
            "types": ["Real", *(v.type for v in columns)],
            "start": exp.start,
            "stop": None if exp.endless else exp.stop,
            "step": exp.step,
            "sample": self.interval * exp.step,
            **self.hello,
        }
        self._send(json_frame(HELLO, hello))

    def simulation_initialized(self, tick: int) -> None:
        self.step_complete(tick)

    def step_complete(self, tick: int) -> None:
        if self.sock is None:
            return
        self.refresh(tick)
        if self.rows == self.capacity:  # the listener is behind: a coarser series
            half = self.block[0 : self.rows : 2]
            self.block[: len(half)] = half
            self.rows = len(half)
            self.thinned += 1
        row = self.block[self.rows]
        row[0] = self.time(tick)
        for view, first, last in self.slices:
            row[first:last] = view
        self.rows += 1
        now = clock.monotonic()
        if now - self.last >= self.period:
            self.last = now
            self.flush(now)
            self._commands()

    def flush(self, now: float | None = None) -> None:
        """Send the rows of the block (unless the socket still holds back earlier bytes)."""
        if self.sock is None or not self.rows:
            return
        if self.pending and not self._send(b""):
            return
        meta = {"wall": clock.monotonic() if now is None else now, "thinned": self.thinned}
        if self.status is not None:
            meta.update(self.status())
        self._send(rows_frame(meta, self.block[: self.rows]))
        self.rows = 0

    def _send(self, data: bytes) -> bool:
        """Send what is pending and ``data`` without waiting; True when all of it went."""
        self.pending += data
        try:
            while self.pending:
                sent = self.sock.send(self.pending)
                self.pending = self.pending[sent:]
        except (BlockingIOError, InterruptedError):
            return False
        except OSError:  # the listener went away: the run goes on without it
            self.sock = None
            self.pending = b""
            return False
        return True

    def _receive(self) -> list[dict] | None:
        """The commands the listener sent (none waiting: []), or None when it went away."""
        try:
            data = self.sock.recv(65536)
        except (BlockingIOError, InterruptedError):
            return []
        except OSError:
            data = b""
        if not data:
            self.sock = None
            return None
        try:
            frames = self.commands.feed(data)
            return [json.loads(p) for kind, p in frames if kind == COMMAND]
        except ValueError:  # not our listener's frames
            self.sock = None
            return None

    def _commands(self) -> None:
        commands = self._receive()
        if commands and any(c.get("command") == "pause" for c in commands):
            if commands[-1].get("command") != "resume":
                self._hold()

    def _hold(self) -> None:
        """Wait for ``resume`` (or the listener's end); a stop signal ends the wait."""
        started = clock.monotonic()
        self._send(json_frame(STATUS, {"state": "paused", "wall": started}))
        while self.sock is not None:
            readable, _, _ = select.select([self.sock], [], [], 0.5)
            if self.pending:
                self._send(b"")
            if not readable:
                continue
            commands = self._receive()
            if commands is None or any(c.get("command") == "resume" for c in commands):
                break
        held = clock.monotonic() - started
        self.paused_seconds += held
        if self.sock is not None:
            self._send(json_frame(STATUS, {"state": "running", "held": held}))
        if self.on_hold is not None:
            self.on_hold(held)

    def simulation_ended(self, tick: int | None, failure: BaseException | None) -> None:
        if self.sock is None:
            return
        self.flush()
        state = {"state": "ended", "failure": None if failure is None else str(failure) or
                 type(failure).__name__, "tick": tick}  # fmt: skip
        self._send(json_frame(STATUS, state))
        self._drain(1.0)

    def report(self, info: dict) -> None:
        info["live"] = {"paused_seconds": self.paused_seconds, "thinned": self.thinned}
        if self.sock is not None:
            self._send(json_frame(STATUS, {"record": info}))
            self._drain(1.0)

    def _drain(self, seconds: float) -> None:
        """Wait at most ``seconds`` for the socket to take what is pending (at the end)."""
        deadline = clock.monotonic() + seconds
        while self.pending and self.sock is not None and clock.monotonic() < deadline:
            select.select([], [self.sock], [], max(0.0, deadline - clock.monotonic()))
            self._send(b"")
