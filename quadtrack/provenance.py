"""What quadtrack adds to the ``versions`` of a run's ``run.json`` (the core records the
distributions the process loaded; see :mod:`orchestrator.engine.run_record`): the commit of
the checkout it runs from, ``+dirty`` with uncommitted changes."""

from __future__ import annotations

import functools
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@functools.cache
def provenance() -> dict:
    """``{"quadtrack_commit": <commit or None>}``: None outside a git checkout."""
    return {"quadtrack_commit": git_commit(ROOT)}


def git_commit(folder: Path) -> str | None:
    """The commit checked out in ``folder`` (``+dirty`` with uncommitted changes to tracked
    files), or None when it is no git checkout or git is missing."""
    if not (folder / ".git").exists():
        return None
    try:
        head = subprocess.run(
            ["git", "-C", str(folder), "rev-parse", "HEAD"],
            capture_output=True, text=True, timeout=5,
        )  # fmt: skip
        dirty = subprocess.run(
            ["git", "-C", str(folder), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True, text=True, timeout=5,
        )  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        return None
    if head.returncode != 0:
        return None
    return head.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")
