"""The live view's web application (Starlette): the page, its scripts, the run's own files
and the WebSocket the page talks to.

Routes: ``/`` the page (``static/index.html``), ``/static/...`` its scripts and styles (all
shipped in the package: nothing from another host), ``/run/...`` the files of the run's
folder (a run's figures, ``result.csv``, ``report.html``; nothing outside it:
:func:`run_file`), ``/ws`` the WebSocket (:mod:`quadtrack.live.hub`).

Served on loopback (the default), the app answers only requests addressed to a loopback
name (``Host``), and a WebSocket only from its own page (``Origin``): another site open in
the same browser can neither read the run nor pause it.
"""

from __future__ import annotations

import asyncio
from pathlib import Path, PurePosixPath

from starlette.applications import Starlette
from starlette.middleware import Middleware
from starlette.middleware.trustedhost import TrustedHostMiddleware
from starlette.responses import FileResponse, PlainTextResponse
from starlette.routing import Mount, Route, WebSocketRoute
from starlette.staticfiles import StaticFiles
from starlette.websockets import WebSocket, WebSocketDisconnect

from .hub import Client, Hub

STATIC = Path(__file__).parent / "static"
LOOPBACK = ("127.0.0.1", "localhost", "::1", "[::1]")


def safe_path(root: Path, relative: str) -> Path | None:
    """The regular file ``relative`` names inside ``root``, or None: an absolute path, a
    ``..`` or hidden part (``.lock``), a backslash, or a link out of ``root`` is refused."""
    if not relative or relative.startswith("/") or "\\" in relative or "\x00" in relative:
        return None
    parts = PurePosixPath(relative).parts
    if any(part in ("", ".", "..") or part.startswith(".") for part in parts):
        return None
    base = root.resolve()
    path = (base / relative).resolve()
    if not path.is_relative_to(base) or not path.is_file():
        return None
    return path


def run_files(root: Path | None) -> list[str]:
    """The files of the run's folder that ``/run/`` serves (not hidden), sorted."""
    if root is None or not root.is_dir():
        return []
    return sorted(p.name for p in root.iterdir() if p.is_file() and not p.name.startswith("."))


def make_app(hub: Hub, root: Path | None, host: str, port: int) -> Starlette:
    """The application over ``hub``, serving the files of ``root`` (None: none)."""

    async def page(request):
        return FileResponse(STATIC / "index.html", headers={"Cache-Control": "no-store"})

    async def run_file(request):
        path = None if root is None else safe_path(root, request.path_params["path"])
        if path is None:
            return PlainTextResponse("not found", status_code=404)
        return FileResponse(path, headers={"Cache-Control": "no-store"})

    origins = {f"http://{name}:{port}" for name in LOOPBACK}

    async def socket(websocket: WebSocket):
        origin = websocket.headers.get("origin")
        if host in LOOPBACK and origin is not None and origin not in origins:
            await websocket.close(code=1008)
            return
        await websocket.accept()
        client = Client(websocket)
        pump = None
        try:
            await hub.welcome(client)
            pump = asyncio.create_task(client.pump(hub))
            while True:
                message = await websocket.receive_json()
                command = message.get("command") if isinstance(message, dict) else None
                if command in ("pause", "resume") and hub.command is not None:
                    hub.command({"command": command})
                elif command == "seek" and isinstance(message.get("time"), int | float):
                    hub.seek(float(message["time"]))
        except (WebSocketDisconnect, RuntimeError, ValueError):
            pass  # the page closed (or sent what is not JSON)
        finally:
            hub.clients.discard(client)
            if pump is not None:
                pump.cancel()

    middleware = []
    if host in LOOPBACK:
        middleware.append(Middleware(TrustedHostMiddleware, allowed_hosts=list(LOOPBACK)))
    return Starlette(
        routes=[
            Route("/", page),
            Route("/run/{path:path}", run_file),
            Mount("/static", app=StaticFiles(directory=STATIC), name="static"),
            WebSocketRoute("/ws", socket),
        ],
        middleware=middleware,
    )
