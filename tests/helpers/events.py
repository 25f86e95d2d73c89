"""Waiting for another process without sleeping: :func:`wait_until` wakes on the events that
can change what it waits for (a file created or written in a folder, the process's exit)
and checks the condition each time, never on a clock tick.

The folder is watched with Linux's inotify (through the C library, no package) and the
process with a pidfd (``os.pidfd_open``, Linux 5.3), both waited on with one ``select``; the
timeout is only a safety net, so that a broken program fails the test instead of hanging it.
"""

from __future__ import annotations

import ctypes
import os
import select
import subprocess
import time
from collections.abc import Callable
from pathlib import Path

#: inotify(7) events: a file created, written, closed after writing, or moved in
_IN_MODIFY, _IN_CLOSE_WRITE, _IN_MOVED_TO, _IN_CREATE = 0x2, 0x8, 0x80, 0x100
_libc = ctypes.CDLL(None, use_errno=True)


def _watch(folder: Path) -> int:
    """An inotify descriptor that becomes readable when a file in ``folder`` changes."""
    fd = _libc.inotify_init1(os.O_NONBLOCK | os.O_CLOEXEC)
    if fd < 0:
        raise OSError(ctypes.get_errno(), "inotify_init1")
    mask = _IN_MODIFY | _IN_CLOSE_WRITE | _IN_MOVED_TO | _IN_CREATE
    if _libc.inotify_add_watch(fd, os.fsencode(folder), mask) < 0:
        error = ctypes.get_errno()
        os.close(fd)
        raise OSError(error, f"inotify_add_watch {folder}")
    return fd


def wait_until(
    condition: Callable[[], bool],
    folder: Path,
    what: str,
    process: subprocess.Popen | None = None,
    timeout: float = 300.0,
) -> None:
    """Return once ``condition()`` holds, re-checked whenever a file in ``folder`` (created
    if missing) changes; fail (AssertionError naming ``what``) if ``process`` ends first, with
    its stderr, or after ``timeout`` seconds without it (the safety net)."""
    folder.mkdir(parents=True, exist_ok=True)
    watched = _watch(folder)  # before the first check: no change between the two is lost
    exited = os.pidfd_open(process.pid) if process is not None else None
    deadline = time.monotonic() + timeout
    try:
        while not condition():
            if process is not None and process.poll() is not None:
                _out, err = process.communicate()
                raise AssertionError(f"{what}: the process ended ({process.returncode}): {err}")
            waiting = [watched] + ([exited] if exited is not None else [])
            ready, _, _ = select.select(waiting, [], [], max(deadline - time.monotonic(), 0))
            if not ready:
                if process is not None:
                    process.kill()
                raise AssertionError(f"{what}: not within the safety net of {timeout} s")
            if watched in ready:
                try:
                    os.read(watched, 65536)  # the events themselves say nothing more
                except BlockingIOError:
                    pass
    finally:
        os.close(watched)
        if exited is not None:
            os.close(exited)
