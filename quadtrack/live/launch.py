"""Starting the live view (``quadtrack run --live``) and the replay (``quadtrack view``).

:class:`LiveServer` binds the page's address in the run's process (so that a busy port is a
one-line error before the run starts, and the address can be printed at once), starts the
server process (:mod:`quadtrack.live.server`) with that socket and one end of a socket pair,
waits until it is ready and hands the other end to the run's
:class:`orchestrator.engine.feed.Feed`. The server process is in a session of its own (a
Ctrl-C at the terminal goes to the run, which ends it by closing the socket) and ends with
the run; :meth:`LiveServer.close` waits for it, then ends it.

:func:`serve_run` serves a finished run's folder in this process until Ctrl-C.
"""

from __future__ import annotations

import importlib.util
import select
import socket
import subprocess
import sys
from pathlib import Path

from orchestrator.engine.feed import STATUS, Feed, FrameReader
from orchestrator.errors import ConfigError, CosimError

#: Wall seconds the server process has to start (it imports the web stack).
READY_TIMEOUT = 60.0
#: Wall seconds it has to end after the run ended.
END_TIMEOUT = 5.0


def need_web_stack() -> None:
    """One line naming what to install when the web libraries are missing."""
    missing = [m for m in ("starlette", "uvicorn", "websockets") if not importlib.util.find_spec(m)]
    if missing:
        raise ConfigError(f"the live view needs {', '.join(missing)}: pip install "
                          f"{' '.join(missing)}")  # fmt: skip


def listen(host: str, port: int) -> socket.socket:
    """A listening TCP socket on ``host:port`` (port 0: any free one), or a ConfigError."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    try:
        return socket.create_server((host, port), family=family)
    except (OSError, OverflowError) as error:
        reason = getattr(error, "strerror", None) or str(error)
        raise ConfigError(f"cannot serve the page on {host}:{port}: {reason}") from None


def address(listener: socket.socket, host: str) -> str:
    port = listener.getsockname()[1]
    shown = f"[{host}]" if ":" in host else host
    return f"http://{shown}:{port}/"


def live_hello(system, config) -> dict:
    """What the page needs beyond the columns: the config's name, the mission's spec and
    the camera's parameters (to render its image as the run does)."""
    spec = system.sections.get("mission")
    hello = {"config": Path(str(config)).name, "mission": None, "camera": None}
    if spec is not None and hasattr(spec, "as_dict"):
        hello["mission"] = spec.as_dict()
        camera = next((c for c in system.components if c.name == spec.roles.get("camera")), None)
        if camera is not None:
            hello["camera"] = dict(camera.values)
    return hello


class LiveServer:
    """The live view's server process of one run (see the module docstring)."""

    def __init__(self, process: subprocess.Popen, sock: socket.socket, url: str, hello: dict):
        self.process = process
        self.sock = sock
        self.url = url
        self.hello = hello

    @classmethod
    def start(cls, system, config, out, host: str = "127.0.0.1", port: int = 0) -> LiveServer:
        need_web_stack()
        listener = listen(host, port)
        url = address(listener, host)
        ours, theirs = socket.socketpair()
        command = [sys.executable, "-m", "quadtrack.live.server",
                   "--listen-fd", str(listener.fileno()), "--feed-fd", str(theirs.fileno()),
                   "--host", host, "--port", str(listener.getsockname()[1]),
                   "--root", str(Path(out).resolve())]  # fmt: skip
        try:
            process = subprocess.Popen(
                command, pass_fds=(listener.fileno(), theirs.fileno()),
                stdin=subprocess.DEVNULL, start_new_session=True,
            )  # fmt: skip
        finally:
            listener.close()
            theirs.close()
        server = cls(process, ours, url, live_hello(system, config))
        if not server._ready():
            server.close()
            raise CosimError("the live view's server did not start (its error is above)")
        return server

    def _ready(self) -> bool:
        """Wait (at most READY_TIMEOUT) for the server's ready frame."""
        frames = FrameReader()
        while True:
            readable, _, _ = select.select([self.sock], [], [], READY_TIMEOUT)
            data = self.sock.recv(4096) if readable else b""
            if not data:
                return False
            for kind, _payload in frames.feed(data):
                if kind == STATUS:
                    return True

    def feed(self, pacer=None) -> Feed:
        """The run's observer that feeds this server (and is held by its pause)."""
        status = None
        if pacer is not None:

            def status() -> dict:
                return {"lag": pacer.lag, "factor": pacer.factor}

        return Feed(self.sock, hello=self.hello, status=status,
                    on_hold=None if pacer is None else pacer.hold)  # fmt: skip

    def close(self) -> None:
        """End the feed and wait for the server to end (then end it)."""
        try:
            self.sock.shutdown(socket.SHUT_RDWR)
        except OSError:
            pass
        self.sock.close()
        try:
            self.process.wait(timeout=END_TIMEOUT)
        except subprocess.TimeoutExpired:
            self.process.terminate()
            try:
                self.process.wait(timeout=END_TIMEOUT)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()


def serve_run(folder, host: str = "127.0.0.1", port: int = 0) -> int:
    """``quadtrack view``: serve the page over the finished run in ``folder`` until
    Ctrl-C (its address the first line of output)."""
    from .app import run_files
    from .hub import Hub
    from .replay import replay_hello
    from .server import serve

    need_web_stack()
    folder = Path(folder)
    hello, block, record = replay_hello(folder)
    listener = listen(host, port)
    print(f"view: {address(listener, host)} (Ctrl-C to stop)", flush=True)
    hub = Hub("replay", files=run_files(folder))
    hub.start(hello)
    hub.add_rows(block)
    hub.set_status(state="replay", record=record, time=float(block[-1, 0]))
    serve(hub, listener, folder, host, listener.getsockname()[1])
    raise KeyboardInterrupt  # the server ended on a stop signal
