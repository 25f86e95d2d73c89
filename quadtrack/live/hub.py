"""The state a live view serves and its browsers: one :class:`Hub` per server, one
:class:`Client` per open page.

The hub holds what the page needs (the hello: column names, units, the mission's parts, the
camera; the :class:`~quadtrack.live.history.History` of rows; the run's status; the latest
camera image) and hands every change to each client. A client sends at most
:data:`MESSAGES` messages a second: rows that came meanwhile go as one message, of the
status and the image only the latest, so a slow browser gets a coarser view and never slows
the others or the run. Images are rendered one at a time, at most :data:`FPS` a second and
only while a page is open (:meth:`Hub.render_loop`).

Messages to the browser: JSON text (``hello``, ``status``) and binary, little-endian:
rows (``<BxxxII4x``: tag 1, rows, columns, then float64 values row by row) and images
(``<BxxxI``: tag 2, the length of a JSON header with the row's ``time`` and the detected
pixels, the header, then the JPEG).
"""

from __future__ import annotations

import asyncio
import json
import struct
import time as clock

import numpy as np

from .camera import CameraImages, describe
from .history import History
from .mission import MissionView

ROWS_HEADER = struct.Struct("<BxxxII4x")
IMAGE_HEADER = struct.Struct("<BxxxI")
#: Messages a second to one browser at most; camera images a second at most.
MESSAGES = 20
FPS = 8
#: Rows a browser gets when it connects (spread over the run so far).
SNAPSHOT_ROWS = 2000


def rows_message(block: np.ndarray) -> bytes:
    block = np.ascontiguousarray(block, dtype="<f8")
    return ROWS_HEADER.pack(1, block.shape[0], block.shape[1]) + block.tobytes()


def image_message(header: dict, jpeg: bytes) -> bytes:
    text = json.dumps(header).encode()
    return IMAGE_HEADER.pack(2, len(text)) + text + jpeg


def finite(value):
    """``value`` with NaN and infinities as None (JSON has none), recursively."""
    if isinstance(value, float):
        return value if value == value and abs(value) != float("inf") else None
    if isinstance(value, dict):
        return {k: finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [finite(v) for v in value]
    return value


def record_summary(record: dict) -> dict:
    """What the page shows of the run's record (run.json): status, times, the pacing."""
    keys = ("status", "message", "simulated_time", "wall_time", "real_time_factor", "realtime")
    return finite({k: record.get(k) for k in keys if k in record})


class Client:
    """One open page: what it has not been sent yet."""

    def __init__(self, websocket):
        self.websocket = websocket
        self.rows: list[np.ndarray] = []
        self.status = False
        self.image = False
        self.wake = asyncio.Event()

    def push_rows(self, block: np.ndarray) -> None:
        self.rows.append(block)
        if len(self.rows) > 200:  # a browser far behind: one block, every other row
            self.rows = [np.vstack(self.rows)[::2]]
        self.wake.set()

    async def pump(self, hub: Hub) -> None:
        """Send what changed, at most :data:`MESSAGES` times a second, until closed."""
        while True:
            await self.wake.wait()
            self.wake.clear()
            await self.send(hub)
            await asyncio.sleep(1.0 / MESSAGES)  # the rate limit, not a synchronisation

    async def send(self, hub: Hub) -> None:
        if self.rows:
            block, self.rows = np.vstack(self.rows), []
            await self.websocket.send_bytes(rows_message(block))
        if self.status:
            self.status = False
            await self.websocket.send_text(json.dumps(hub.status_message()))
        if self.image and hub.image is not None:
            self.image = False
            await self.websocket.send_bytes(hub.image)


class Hub:
    """What the server serves (see the module docstring); ``mode``: live or replay."""

    def __init__(self, mode: str, files=()):
        self.mode = mode
        self.files = list(files)
        self.hello: dict | None = None
        self.history: History | None = None
        self.mission: MissionView | None = None
        self.images: CameraImages | None = None
        self.status = {"state": "starting"}
        self.clients: set[Client] = set()
        self.image: bytes | None = None
        self.wanted: np.ndarray | None = None
        self.render = asyncio.Event()
        self.command = None  # command(dict): to the run (live)
        self.pace: list[tuple[float, float]] = []  # (wall, simulated) of recent frames
        self.factors: list[tuple[float, float]] = []  # (simulated, real-time factor)
        self.opened = asyncio.Event()  # the hello is in

    def start(self, hello: dict) -> None:
        """The run's hello (the feed's, or a finished run's)."""
        names = list(hello["names"])
        self.mission = MissionView.of(names, hello.get("mission"))
        camera_values = hello.get("camera") or {}
        self.images = CameraImages.of(names, hello.get("mission"), camera_values)
        columns = names + (self.mission.derived if self.mission is not None else [])
        units = list(hello.get("units") or [""] * len(names))
        units += ["m", "m", "m", "m/s", "m/s", "m/s", "m"][: len(columns) - len(names)]
        page = None
        if self.mission is not None:
            page = self.mission.page(describe(camera_values))
        self.hello = {
            "type": "hello",
            "mode": self.mode,
            "config": hello.get("config"),
            "names": columns,
            "units": units,
            "stop": hello.get("stop"),
            "start": hello.get("start", 0.0),
            "mission": page,
            "files": self.files,
        }
        self.history = History(len(columns))
        self.opened.set()

    def add_rows(self, block: np.ndarray, meta: dict | None = None) -> None:
        if self.history is None:
            return
        if self.mission is not None:
            block = self.mission.extend(block)
        self.history.append(block)
        for client in self.clients:
            client.push_rows(block)
        if meta is not None:
            self._pace(meta, float(block[-1, 0]))
        self.want(block[-1])

    def _pace(self, meta: dict, simulated: float) -> None:
        """The real-time factor over the last two seconds of wall clock, the pacing's lag."""
        wall = float(meta.get("wall", clock.monotonic()))
        self.pace = [p for p in self.pace if wall - p[0] <= 2.0] + [(wall, simulated)]
        (w0, s0), (w1, s1) = self.pace[0], self.pace[-1]
        rtf = (s1 - s0) / (w1 - w0) if w1 > w0 else None
        if rtf is not None:
            self.factors.append((simulated, rtf))
            if len(self.factors) > 4000:  # an endless run's: every other point
                self.factors = self.factors[::2]
        self.set_status(state=self.status.get("state") if self.status.get("state") == "paused"
                        else "running", time=simulated, rtf=rtf, lag=meta.get("lag"),
                        factor=meta.get("factor"))  # fmt: skip

    def set_status(self, **changes) -> None:
        self.status.update(changes)
        if changes.get("state") == "paused":
            self.pace = []
        for client in self.clients:
            client.status = True
            client.wake.set()

    def status_message(self) -> dict:
        return finite({"type": "status", **self.status})

    def want(self, row: np.ndarray) -> None:
        """Render the image of ``row`` next (the latest asked for wins)."""
        if self.images is not None:
            self.wanted = np.array(row)
            self.render.set()

    async def render_loop(self) -> None:
        """Render the wanted rows' images, one at a time, at most :data:`FPS` a second,
        only while a page is open."""
        while True:
            await self.render.wait()
            self.render.clear()
            if not self.clients or self.wanted is None or self.images is None:
                continue
            row, self.wanted = self.wanted, None
            jpeg = await asyncio.to_thread(self.images.jpeg, row)
            self.image = image_message(self._pixels(row), jpeg)
            for client in self.clients:
                client.image = True
                client.wake.set()
            await asyncio.sleep(1.0 / FPS)  # the rate limit, not a synchronisation

    def _pixels(self, row: np.ndarray) -> dict:
        """The image's time and the camera's pixels of its row (the detected vertices)."""
        names = self.hello["names"]
        columns = (self.hello.get("mission") or {}).get("columns", {})
        value = {k: float(row[names.index(c)]) for k, c in columns.items()
                 if k.startswith("camera.")}  # fmt: skip
        return finite({"time": float(row[0]), **value})

    async def welcome(self, client: Client) -> None:
        """A page opened: the hello, the rows so far, the status and the latest image."""
        await asyncio.wait_for(self.opened.wait(), timeout=None)
        await client.websocket.send_text(json.dumps(finite(self.hello)))
        rows = SNAPSHOT_ROWS if self.mode == "live" else 6 * SNAPSHOT_ROWS
        await client.websocket.send_bytes(rows_message(self.history.snapshot(rows)))
        await client.websocket.send_text(json.dumps(self.status_message()))
        if self.factors:
            t, v = zip(*self.factors)
            await client.websocket.send_text(json.dumps(finite({"type": "factors", "t": t,
                                                                "v": v})))  # fmt: skip
        self.clients.add(client)
        if self.image is not None:
            await client.websocket.send_bytes(self.image)
        elif self.history.count:
            self.want(self.history.rows[-1])

    def seek(self, time: float) -> None:
        """A replay's slider moved: render the image at ``time``."""
        if self.history is not None:
            row = self.history.at(time)
            if row is not None:
                self.want(row)

    async def flush(self) -> None:
        """Send every page what it has not been sent (before the server ends)."""
        for client in list(self.clients):
            try:
                await client.send(self)
            except Exception:  # noqa: BLE001 - a page that went away meanwhile
                self.clients.discard(client)
