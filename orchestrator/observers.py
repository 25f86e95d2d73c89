"""Observers (libcosim's): the recorder and the result writers.

The recorder fills one preallocated float64 array, a row every ``every`` ticks, straight from
the ctypes arrays of the components' batched gets (numpy views, no copy per value): the
execution orders each get so that the recorded variables come first. ``result()`` turns the
rows recorded so far into a structured array with ``time`` and one ``component.variable``
column per recorded variable (float64, int64 or bool), the shape fmpy uses.

``write_csv`` streams that array to a CSV file that ``fmpy.util.read_csv`` reads (quoted header,
time first, Booleans as 0/1, Reals with 17 significant digits); ``write_run_json`` writes what
is needed to reproduce and audit the run.
"""

from __future__ import annotations

import json
import platform
import sys
from importlib import metadata
from pathlib import Path

import numpy as np

_DTYPES = {"Real": np.float64, "Integer": np.int64, "Boolean": np.bool_}


class Recorder:
    def __init__(self, columns, slices, rows: int, every: int, start: float, step: float):
        """``columns``: recorded Variables in column order; ``slices``: ``(view, first,
        last)`` with ``view`` a numpy view of a get batch's values whose first entries are the
        columns ``first:last``."""
        self.columns = list(columns)
        self.slices = list(slices)
        self.every = every
        self.start = start
        self.step = step
        self.data = np.zeros((rows, 1 + len(self.columns)))
        self.rows = 0

    def record(self, tick: int) -> None:
        row = self.data[self.rows]
        row[0] = self.start + tick * self.step
        for view, first, last in self.slices:
            row[first:last] = view
        self.rows += 1

    def result(self, order=None) -> np.ndarray:
        """The rows so far as a structured array, columns in ``order`` (Variables; default:
        the recording order)."""
        index = {v.full: 1 + i for i, v in enumerate(self.columns)}
        chosen = list(order) if order is not None else self.columns
        dtype = [("time", np.float64)] + [(v.full, _DTYPES[v.type]) for v in chosen]
        out = np.zeros(self.rows, dtype=dtype)
        out["time"] = self.data[: self.rows, 0]
        for v in chosen:
            out[v.full] = self.data[: self.rows, index[v.full]]
        return out


def write_csv(path: str | Path, result: np.ndarray, chunk: int = 10_000) -> None:
    """Stream ``result`` (structured array) to ``path`` in chunks of rows."""
    names = result.dtype.names
    formats = []
    for name in names:
        kind = result.dtype[name].kind
        formats.append("%.17g" if kind == "f" else "%d")
    with open(path, "w") as handle:
        handle.write(",".join(f'"{n}"' for n in names) + "\n")
        for first in range(0, len(result), chunk):
            part = result[first : first + chunk]
            columns = np.column_stack([part[n].astype(np.float64) for n in names])
            np.savetxt(handle, columns, fmt=formats, delimiter=",")


def versions() -> dict:
    out = {"python": sys.version.split()[0], "platform": platform.platform()}
    for package in ("quadtrack", "fmpy", "pythonfmu", "numpy", "PyYAML"):
        try:
            out[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            out[package] = None
    return out


def fmu_info(system) -> dict:
    from .slave import file_hash

    info = {}
    for comp in system.components:
        d = comp.description
        info[comp.name] = {
            "fmu": str(comp.fmu),
            "sha256": file_hash(comp.fmu),
            "modelName": d.modelName,
            "guid": d.guid,
            "version": d.version,
            "generationTool": d.generationTool,
            "generationDateAndTime": d.generationDateAndTime,
        }
    return info


def write_run_json(path: str | Path, system, info: dict) -> None:
    exp = system.experiment
    record = {
        "config": system.source,
        "resolved": _plain(system.resolved),
        "experiment": {
            "start": exp.start,
            "stop": exp.stop,
            "step": exp.step,
            "ticks": exp.ticks,
            "seed": exp.seed,
            "algorithm": exp.algorithm,
        },
        "component_values": {c.name: dict(c.values) for c in system.components},
        "versions": versions(),
        "fmus": fmu_info(system),
        "warnings": list(system.warnings),
        **info,
    }
    Path(path).write_text(json.dumps(_plain(record), indent=2, default=str) + "\n")


def _plain(value):
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, float) and value != value:
        return "nan"
    return value
