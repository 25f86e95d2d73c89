"""The live view's server without a browser: what it serves and refuses (paths out of the run's
folder, foreign hosts and origins), its bounded history, and the command line's one-line
errors."""

from __future__ import annotations

import json
import os
import select
import signal
import socket
import subprocess
import sys

import numpy as np
import pytest

from quadtrack.live.app import safe_path
from quadtrack.live.history import History
from tests.live_helpers import ROOT, Served


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory):
    """A small finished run's folder (the master's test FMUs: no mission) with a file
    outside it that nobody may read."""
    base = tmp_path_factory.mktemp("served")
    (base / "secret.txt").write_text("not yours")
    out = base / "run"
    out.mkdir()
    names = ["time", "src.y", "gain.y"]
    rows = np.column_stack([np.arange(50) * 0.01, np.arange(50) * 0.01, np.arange(50) * 0.02])
    (out / "result.csv").write_text(",".join(f'"{n}"' for n in names) + "\n" + "\n".join(
        ",".join(repr(float(v)) for v in row) for row in rows) + "\n")  # fmt: skip
    (out / "run.json").write_text(json.dumps({"status": "completed", "config": "chain.yaml"}))
    (out / ".lock").write_text("1\n")
    return out


@pytest.fixture(scope="module")
def view(run_folder):
    served = Served("view", str(run_folder), "--port", "0")
    yield served
    served.kill()


def test_view_says_its_address_first_and_serves_the_page(view):
    assert view.first.startswith("view: http://127.0.0.1:") and view.host == "127.0.0.1"
    status, body = view.request("/")
    assert status == 200 and b"quadtrack" in body
    assert view.request("/static/vendor/uPlot.iife.min.js")[0] == 200
    status, body = view.request("/run/run.json")
    assert status == 200 and json.loads(body)["status"] == "completed"


@pytest.mark.parametrize("path", [
    "/run/../secret.txt", "/run/..%2fsecret.txt", "/run/%2e%2e/secret.txt",
    "/run/%2e%2e%2fsecret.txt", "/run/%252e%252e/secret.txt", "/run//etc/passwd",
    "/run/%2Fetc%2Fpasswd", "/run/.lock", "/run/", "/run/nothing.csv",
    "/static/../app.py", "/static/%2e%2e/app.py", "/../secret.txt",
])  # fmt: skip
def test_nothing_outside_the_run_folder_is_served(view, path):
    status, body = view.request(path)
    assert status == 404 and b"not yours" not in body and b"root:" not in body


def test_a_foreign_host_is_refused(view):
    # DNS rebinding: a page of another site resolved to 127.0.0.1 sends its own Host
    status, _body = view.request("/run/run.json", headers={"Host": "evil.example"})
    assert status == 400


def test_a_websocket_from_another_origin_is_refused(view):
    from websockets.exceptions import InvalidStatus
    from websockets.sync.client import connect

    uri = f"ws://127.0.0.1:{view.port}/ws"
    with connect(uri, origin=f"http://127.0.0.1:{view.port}") as ours:
        hello = json.loads(ours.recv(timeout=30))
        assert hello["type"] == "hello" and hello["names"] == ["time", "src.y", "gain.y"]
        assert hello["mission"] is None and hello["mode"] == "replay"
    with pytest.raises((InvalidStatus, ConnectionError, OSError)):
        with connect(uri, origin="http://evil.example") as theirs:
            theirs.recv(timeout=30)


def test_view_ends_on_ctrl_c(run_folder):
    served = Served("view", str(run_folder), "--port", "0")
    status, _out, err = served.interrupt()
    assert status == 130 and "Traceback" not in err
    with pytest.raises(OSError):
        socket.create_connection(("127.0.0.1", served.port), timeout=5).close()


def test_the_live_server_ends_with_its_run_even_a_killed_one(test_fmus, tmp_path):
    from websockets.exceptions import ConnectionClosed
    from websockets.sync.client import connect

    config = tmp_path / "endless.yaml"
    config.write_text(
        "experiment: {stop: .inf, step: 0.001}\n"
        f"components: {{src: {{fmu: '{test_fmus['QttIntegrator']}', start: {{u: 1.0}}}}}}\n"
        "record: {interval: 0.01, variables: [src.y]}\n"
    )
    served = Served("run", str(config), "--out", str(tmp_path / "out"), "--live", "0",
                    "--realtime", "1", "--quiet")  # fmt: skip
    ended = None  # the server process, readable once it has ended
    try:
        uri = f"ws://127.0.0.1:{served.port}/ws"
        with connect(uri, origin=f"http://127.0.0.1:{served.port}") as page:
            hello = json.loads(page.recv(timeout=60))
            assert hello["type"] == "hello" and hello["mode"] == "live"
            run = served.process.pid
            with open(f"/proc/{run}/task/{run}/children") as children:
                (server,) = map(int, children.read().split())
            ended = os.pidfd_open(server)
            os.kill(run, signal.SIGKILL)  # the run can tell nobody: its socket closes
            assert served.wait()[0] == -signal.SIGKILL
            with pytest.raises(ConnectionClosed):  # the page is told, the server ends
                while True:
                    page.recv(timeout=60)
        assert select.select([ended], [], [], 60)[0] == [ended]
        with pytest.raises(OSError):
            socket.create_connection(("127.0.0.1", served.port), timeout=5).close()
    finally:
        served.kill()
        if ended is not None:
            if not select.select([ended], [], [], 0)[0]:  # the test failed: end the server
                signal.pidfd_send_signal(ended, signal.SIGKILL)
            os.close(ended)


def test_safe_path_refuses_every_way_out(tmp_path):
    root = tmp_path / "run"
    root.mkdir()
    (root / "a.png").write_bytes(b"x")
    (tmp_path / "outside").write_text("no")
    (root / "link").symlink_to(tmp_path / "outside")
    assert safe_path(root, "a.png") == (root / "a.png").resolve()
    bad_ones = ["../outside", "/etc/passwd", "link", ".", "", "a.png/..", "x\\..\\y",
                "sub/../a.png"]
    for bad in bad_ones:
        assert safe_path(root, bad) is None, bad


def test_the_history_stays_bounded_and_spans_the_run():
    history = History(2, capacity=100)
    for start in range(0, 10_000, 50):
        t = np.arange(start, start + 50, dtype=float)
        history.append(np.column_stack([t, 2 * t]))
    assert history.count <= 100 and history.thinned > 0
    rows = history.rows
    assert rows[0, 0] == 0.0 and rows[-1, 0] == 9999.0 and np.all(np.diff(rows[:, 0]) > 0)
    snapshot = history.snapshot(10)
    assert len(snapshot) <= 11 and snapshot[-1, 0] == 9999.0
    assert history.at(5000.5)[0] <= 5000.5 and history.at(-1)[0] == 0.0


def quadtrack(*arguments):
    return subprocess.run([sys.executable, "-m", "quadtrack.cli", *arguments], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)  # fmt: skip


def test_bad_options_are_one_line(run_folder):
    busy = socket.create_server(("127.0.0.1", 0))
    try:
        port = str(busy.getsockname()[1])
        for arguments in (["view", str(run_folder), "--port", port],
                          ["view", str(run_folder), "--port", "70000"],
                          ["view", str(run_folder.parent / "missing")],
                          ["run", "configs/paper.yaml", "--realtime", "0"],
                          ["run", "configs/paper.yaml", "--live", "x"]):  # fmt: skip
            done = quadtrack(*arguments)
            assert done.returncode == 2, (arguments, done.stderr)
            lines = done.stderr.strip().splitlines()
            assert len(lines) == 1 and lines[0].startswith("error: "), (arguments, done.stderr)
    finally:
        busy.close()
