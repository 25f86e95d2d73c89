"""What the workers of ``pytest -n 2`` (pytest-xdist) make once for all of them: the first
worker that needs it makes it while holding a lock, the others block on the lock (woken when
it is released, no polling) and reuse what it made. Without xdist it is simply made."""

from __future__ import annotations

import fcntl
import json
import os
from collections.abc import Callable


def once_for_all_workers(tmp_path_factory, name: str, make: Callable[[], object]):
    """``make()`` (a JSON value) once per session, shared by the xdist workers through the
    session's base folder (the parent of every worker's own)."""
    if not os.environ.get("PYTEST_XDIST_WORKER"):
        return make()
    shared = tmp_path_factory.getbasetemp().parent
    made = shared / f"{name}.json"
    with open(shared / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released by the maker's close, or its death
        if not made.exists():  # the first, or the maker failed: make it here
            made.write_text(json.dumps(make()))
    return json.loads(made.read_text())
