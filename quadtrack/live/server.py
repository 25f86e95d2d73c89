"""The live view's server process: ``python -m quadtrack.live.server --listen-fd N --feed-fd M
...``, started by :class:`quadtrack.live.launch.LiveServer` for ``quadtrack run --live``.

It serves the page on the listening socket it is given (bound by the run's process, so the
address is known and printed before this process starts) and reads the run's
:class:`orchestrator.engine.feed.Feed` frames from the other socket; the page's pause and
resume go back on it. The run's process holds the GIL of the simulation alone: the server,
the browsers' traffic and the rendering of the camera images are this process's. It ends
when the run ends (the feed's socket closes, whether the run completed, failed, was
interrupted or was killed), after telling the pages so.

:func:`serve` runs an application over a hub on uvicorn, here and for ``quadtrack view``.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import socket
from pathlib import Path

from orchestrator.engine.feed import (
    COMMAND,
    HELLO,
    ROWS,
    STATUS,
    FrameReader,
    json_frame,
    parse_rows,
)

from .app import make_app
from .hub import Hub, record_summary


def serve(hub: Hub, listener: socket.socket, root: Path | None, host: str, port: int,
          tasks=()) -> None:  # fmt: skip
    """Serve ``hub`` on ``listener`` until the server is told to end (a signal, or a task:
    each of ``tasks`` is called with the uvicorn server and run beside it)."""
    import uvicorn

    app = make_app(hub, root, host, port)
    config = uvicorn.Config(app, log_level="warning", lifespan="off",
                            timeout_graceful_shutdown=2)  # fmt: skip
    server = uvicorn.Server(config)

    async def main() -> None:
        background = [asyncio.create_task(task(server)) for task in tasks]
        background.append(asyncio.create_task(hub.render_loop()))
        try:
            await server.serve(sockets=[listener])
        finally:
            for task in background:
                task.cancel()

    asyncio.run(main())


async def read_feed(hub: Hub, sock: socket.socket, server) -> None:
    """The run's frames into the hub until the run's process closes the socket; then the
    pages are told and the server ends."""
    reader, writer = await asyncio.open_connection(sock=sock)

    def command(value: dict) -> None:
        writer.write(json_frame(COMMAND, value))

    hub.command = command
    frames = FrameReader()
    try:
        while data := await reader.read(1 << 16):
            for kind, payload in frames.feed(data):
                if kind == HELLO:
                    hub.start(json.loads(payload))
                elif kind == ROWS:
                    meta, block = parse_rows(payload)
                    hub.add_rows(block, meta)
                elif kind == STATUS:
                    status = json.loads(payload)
                    if "record" in status:
                        hub.set_status(record=record_summary(status["record"]))
                    elif "state" in status:
                        hub.set_status(**status)
    except (ConnectionError, ValueError):
        pass  # the run's process went away, or sent what is not a frame
    finally:
        hub.command = None
        if hub.status.get("state") != "ended":
            hub.set_status(state="ended")
        await hub.flush()
        server.should_exit = True


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(prog="python -m quadtrack.live.server")
    parser.add_argument("--listen-fd", type=int, required=True)
    parser.add_argument("--feed-fd", type=int, required=True)
    parser.add_argument("--host", required=True)
    parser.add_argument("--port", type=int, required=True)
    parser.add_argument("--root", default=None)
    args = parser.parse_args(argv)
    listener = socket.socket(fileno=args.listen_fd)
    feed = socket.socket(fileno=args.feed_fd)
    feed.sendall(json_frame(STATUS, {"ready": True}))
    root = Path(args.root) if args.root else None
    hub = Hub("live")
    serve(hub, listener, root, args.host, args.port,
          tasks=[lambda server: read_feed(hub, feed, server)])  # fmt: skip


if __name__ == "__main__":
    main()
