"""The result files: ``result.csv`` (what ``fmpy.util.read_csv`` reads: quoted header, time
first, Booleans as 0/1, Reals with 17 significant digits, so every float64 round-trips) and
JSON (``run.json`` and the application's own files: whole or absent, never half written).
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from ..errors import WriteError


def header(names) -> str:
    return ",".join(f'"{n}"' for n in names) + "\n"


def format_rows(block: np.ndarray, formats: list[str]) -> str:
    """Rows of a float64 2-D array as CSV lines (the one formatting of result.csv)."""
    line = ",".join(formats) + "\n"
    return "".join(line % tuple(row) for row in block.tolist())


def write_csv(path: str | Path, result: np.ndarray, chunk: int = 10_000) -> None:
    """Write ``result`` (structured array) to ``path`` in chunks of rows."""
    names = result.dtype.names
    formats = ["%.17g" if result.dtype[name].kind == "f" else "%d" for name in names]
    with open(path, "w") as handle:
        handle.write(header(names))
        for first in range(0, len(result), chunk):
            part = result[first : first + chunk]
            columns = np.column_stack([part[n].astype(np.float64) for n in names])
            handle.write(format_rows(columns, formats))


def json_value(value):
    """``value`` as plain JSON data: NaN and infinities as null (JSON has none), numpy scalars
    as Python numbers, tuples as lists, keys as strings; anything else as its text."""
    if isinstance(value, dict):
        return {str(k): json_value(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_value(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if value is None or isinstance(value, bool | int | float | str):
        return value
    return str(value)


def write_json(path: str | Path, value) -> None:
    """``value`` (through :func:`json_value`) as indented JSON, one final newline; written to
    a temporary file and renamed, so the file is whole or absent. Raises :class:`WriteError`."""
    path = Path(path)
    text = json.dumps(json_value(value), indent=2, allow_nan=False) + "\n"
    temporary = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        temporary.write_text(text)
        os.replace(temporary, path)
    except OSError as error:
        try:
            temporary.unlink(missing_ok=True)
        except OSError:
            pass
        raise WriteError(path, error) from None
