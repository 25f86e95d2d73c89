"""A campaign's store: ``runs.jsonl``, one JSON line per finished run.

Each record is appended, flushed and fsync'd as its run finishes, so an interruption (Ctrl-C,
a killed machine) loses at most the line being written. :func:`read_store` skips such a torn
line; :class:`Store` ends it with a newline before appending, so the next record starts on a
line of its own.
"""

from __future__ import annotations

import json
import os
from pathlib import Path


def read_store(path: Path) -> dict[int, dict]:
    """Records stored in ``runs.jsonl`` by index (the last one wins; a torn line is skipped)."""
    records: dict[int, dict] = {}
    if not path.is_file():
        return records
    for line in path.read_text().splitlines():
        try:
            record = json.loads(line)
        except json.JSONDecodeError:
            continue  # a line cut by an interruption
        if isinstance(record, dict) and "index" in record:
            records[int(record["index"])] = record
    return records


class Store:
    """Appends one JSON line per finished run and fsyncs it."""

    def __init__(self, path: Path):
        self.path = path
        path.parent.mkdir(parents=True, exist_ok=True)
        if path.is_file() and path.stat().st_size:
            with open(path, "rb+") as handle:  # a torn last line: end it
                handle.seek(-1, os.SEEK_END)
                if handle.read(1) != b"\n":
                    handle.write(b"\n")
        self.handle = open(path, "a")

    def add(self, record: dict) -> None:
        self.handle.write(json.dumps(record, allow_nan=False) + "\n")
        self.handle.flush()
        os.fsync(self.handle.fileno())

    def close(self) -> None:
        self.handle.close()
