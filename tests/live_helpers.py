"""What the live view's tests share: starting ``quadtrack`` with a page (its address is the
first line of its output), ending it, raw HTTP requests, and headless Chromium (Debian's
package, driven by playwright)."""

from __future__ import annotations

import http.client
import os
import selectors
import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update",
         "--disable-sync"]  # fmt: skip


class Served:
    """A ``quadtrack`` command that serves a page: ``url`` from its first line (``timeout``:
    the safety net of the wait for it; a loaded machine takes minutes to load and build)."""

    def __init__(self, *arguments: str, timeout: float = 600.0):
        env = {**os.environ, "PYTHONPATH": str(ROOT)}
        command = [sys.executable, "-m", "quadtrack.cli", *arguments]
        self.process = subprocess.Popen(command, cwd=ROOT, env=env, stdout=subprocess.PIPE,
                                        stderr=subprocess.PIPE, text=True)  # fmt: skip
        self.first = self._first_line(timeout)
        words = [w for w in self.first.split() if w.startswith("http://")]
        if not words:
            self.process.kill()
            _out, err = self.process.communicate()
            raise AssertionError(f"no address on the first line {self.first!r}: {err[-2000:]}")
        self.url = words[0]
        self.host, _, port = self.url[len("http://") :].rstrip("/").rpartition(":")
        self.port = int(port)

    def _first_line(self, timeout: float) -> str:
        with selectors.DefaultSelector() as chosen:  # waits on the pipe, with a bound
            chosen.register(self.process.stdout, selectors.EVENT_READ)
            if not chosen.select(timeout):
                self.process.kill()
                raise AssertionError(f"no output within {timeout} s")
        return self.process.stdout.readline()

    def request(self, path: str, headers=None) -> tuple[int, bytes]:
        """``GET path`` sent as it is written (no normalisation of ``..``)."""
        connection = http.client.HTTPConnection(self.host, self.port, timeout=30)
        try:
            connection.putrequest("GET", path, skip_host=bool(headers and "Host" in headers))
            for name, value in (headers or {}).items():
                connection.putheader(name, value)
            connection.endheaders()
            response = connection.getresponse()
            return response.status, response.read()
        finally:
            connection.close()

    def wait(self, timeout: float = 300.0) -> tuple[int, str, str]:
        out, err = self.process.communicate(timeout=timeout)
        return self.process.returncode, out, err

    def interrupt(self, timeout: float = 60.0) -> tuple[int, str, str]:
        self.process.send_signal(signal.SIGINT)
        return self.wait(timeout)

    def kill(self) -> None:
        if self.process.poll() is None:
            self.process.kill()
            self.process.communicate()


def require_browser() -> None:
    """Skip without Chromium or playwright, except on CI (.ci/run installs both)."""
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        if os.environ.get("CI"):
            raise
        pytest.skip("playwright is not installed (pip install playwright)")
    if not Path(CHROMIUM).exists():
        if os.environ.get("CI"):
            raise AssertionError(f"{CHROMIUM} is missing (.ci/run installs Debian's chromium)")
        pytest.skip("Debian's chromium is not installed (apt-get install chromium)")


class Browser:
    """Headless Chromium with a fresh profile; ``page()`` opens a page and records the
    errors it logs and the addresses it asks for."""

    def __init__(self, size=(1400, 1100)):
        from playwright.sync_api import sync_playwright

        require_browser()
        self.profile = tempfile.mkdtemp(prefix="quadtrack-chromium-")
        self.playwright = sync_playwright().start()
        self.context = self.playwright.chromium.launch_persistent_context(
            self.profile, executable_path=CHROMIUM, args=FLAGS, headless=True,
            viewport={"width": size[0], "height": size[1]},
        )  # fmt: skip
        self.errors: list[str] = []
        self.requests: list[str] = []

    def page(self, url: str):
        page = self.context.new_page()
        page.on("pageerror", lambda error: self.errors.append(str(error)))
        page.on("console", lambda m: m.type == "error" and self.errors.append(m.text))
        page.on("request", lambda request: self.requests.append(request.url))
        page.goto(url)
        return page

    def close(self) -> None:
        self.context.close()
        self.playwright.stop()
        shutil.rmtree(self.profile, ignore_errors=True)
