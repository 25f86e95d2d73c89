"""Observers (libcosim's): the recorder and the result writers.

The recorder fills one preallocated float64 array, a row every ``every`` ticks, straight from
the ctypes arrays of the components' batched gets (numpy views, no copy per value): the
execution orders each get so that the recorded variables come first. ``result()`` turns the
rows recorded so far into a structured array with ``time`` and one ``component.variable``
column per recorded variable (float64, int64 or bool), the shape fmpy uses.

``write_csv`` streams that array to a CSV file that ``fmpy.util.read_csv`` reads (quoted header,
time first, Booleans as 0/1, Reals with 17 significant digits); ``write_run_json`` writes what
is needed to reproduce and audit the run.

Streaming (``Recorder(..., stream=path)``, what ``simulate(out=...)`` uses): the header is
written when the run starts and the rows are appended in blocks of one simulated second (at
least one row, at most :data:`BLOCK_BYTES` of numbers and of text), each block written whole
to an unbuffered file, so a crash (even ``kill -9``) loses at most the last block and never
leaves half a line. A failed write (a full disk) is cut back to the last whole line and raised
as :class:`WriteError` (``<file>: cannot write: <OS reason>``). Memory stays flat (one block);
at the end ``result()`` reads the file back (``%.17g`` round-trips every float64 exactly). The
bytes are those ``write_csv`` would write for the same result: both format with
:func:`format_rows`.

Memory budget: the result is returned in memory (``simulate``), streamed or not; a run whose
result would take more than :data:`MEMORY_BUDGET` bytes (rows x columns x 8) is refused before
any FMU loads (:func:`check_budget`).
"""

from __future__ import annotations

import functools
import json
import math
import os
import platform
import sys
from importlib import metadata
from pathlib import Path

import numpy as np

from ..errors import ConfigError, QuadtrackError
from ..fmi.types import TYPES
from .signals import deferred

#: Bytes a streamed block may take, as float64 numbers and as CSV text (at most 25 bytes a
#: value: ``%.17g`` of a negative float64 with a 3-digit exponent, and its comma).
BLOCK_BYTES = 64 * 2**20
#: Bytes the result of one run may take in memory (float64 rows of time + every column).
MEMORY_BUDGET = 2 * 2**30


class WriteError(QuadtrackError):
    """An output file could not be written: ``<file>: cannot write: <OS reason>``."""

    def __init__(self, path, error: OSError, what: str = "cannot write"):
        reason = error.strerror or str(error)
        super().__init__(f"{path}: {what}: {reason}")
        self.path = path
        self.errno = error.errno


def check_budget(system, streamed: bool = False) -> None:
    """Refuse (``ConfigError``, one line) a result over :data:`MEMORY_BUDGET`."""
    exp = system.experiment
    rows = exp.ticks // system.record_every + 1
    size = rows * (1 + len(system.record)) * 8
    if size > MEMORY_BUDGET:
        raise ConfigError(
            f"experiment: the result would hold {rows} rows x {1 + len(system.record)} "
            f"columns = {size / 2**30:.3g} GiB, over the memory budget of "
            f"{MEMORY_BUDGET / 2**30:g} GiB: raise record.interval or lower experiment.stop "
            "(or record fewer variables)"
        )


class Recorder:
    def __init__(
        self,
        columns,
        slices,
        rows: int,
        every: int,
        start: float,
        step: float,
        stream: str | Path | None = None,
        order=None,
    ):
        """``columns``: recorded Variables in column order; ``slices``: ``(view, first,
        last)`` with ``view`` a numpy view of a get batch's values whose first entries are the
        columns ``first:last``. With ``stream``, rows go to that CSV file in blocks of one
        simulated second (``order``: the file's column order, default ``columns``)."""
        self.columns = list(columns)
        self.slices = list(slices)
        self.every = every
        self.start = start
        self.step = step
        self.rows = 0  # rows in ``data`` (the block not yet written, when streaming)
        self.written = 0  # rows already in the file
        self.path = None if stream is None else Path(stream)
        self._fd = None
        if self.path is None:
            self.capacity = rows + 1  # never reached: everything stays in memory
            self.data = np.zeros((rows, 1 + len(self.columns)))
            return
        self.order = list(order) if order is not None else list(self.columns)
        index = {v.full: 1 + i for i, v in enumerate(self.columns)}
        self.permutation = [0] + [index[v.full] for v in self.order]
        self.formats = ["%.17g"] + [TYPES[v.type].csv_format for v in self.order]
        second = int(min(1.0 / (every * step) + 1e-9, rows))  # a block: one simulated second
        by_size = BLOCK_BYTES // (25 * (1 + len(self.columns)))  # the text is the larger
        self.capacity = max(1, min(rows, second, by_size))
        self.data = np.zeros((self.capacity, 1 + len(self.columns)))
        self.offset = 0  # bytes of whole lines in the file
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        except OSError as error:
            raise WriteError(self.path, error) from None
        self._write(header(["time", *(v.full for v in self.order)]).encode())

    def record(self, tick: int) -> None:
        row = self.data[self.rows]
        row[0] = self.start + tick * self.step
        for view, first, last in self.slices:
            row[first:last] = view
        self.rows += 1
        if self.rows == self.capacity:
            self.flush()

    def flush(self) -> None:
        """Append the rows of the block to the file (one write) and empty the block."""
        if self._fd is None or not self.rows:
            return
        block = self.data[: self.rows][:, self.permutation]
        data = format_rows(block, self.formats).encode()
        with deferred():  # a stop signal must not land between the write and its count
            self._write(data)
            self.written += self.rows
            self.rows = 0

    def _write(self, data: bytes) -> None:
        """Append ``data`` whole; on an error cut the file back to its last whole line, stop
        streaming and raise :class:`WriteError`."""
        view = memoryview(data)
        try:
            while view:
                view = view[os.write(self._fd, view) :]
        except OSError as error:
            fd, self._fd = self._fd, None
            try:
                os.ftruncate(fd, self.offset)
            except OSError:
                pass
            os.close(fd)
            self.rows = 0
            raise WriteError(self.path, error) from None
        self.offset += len(data)

    def count(self) -> int:
        """Rows kept: in the file when streaming, else in memory."""
        return self.written if self.path is not None else self.rows

    def close(self) -> None:
        if self._fd is not None:
            self.flush()
            os.close(self._fd)
            self._fd = None

    def result(self, order=None) -> np.ndarray:
        """The rows so far as a structured array, columns in ``order`` (Variables; default:
        the recording order). When streaming, flushes, closes and reads the file back."""
        if self.path is not None:
            self.close()
            return self._read_back(order)
        index = {v.full: 1 + i for i, v in enumerate(self.columns)}
        chosen = list(order) if order is not None else self.columns
        dtype = [("time", np.float64)] + [(v.full, TYPES[v.type].dtype) for v in chosen]
        out = np.zeros(self.rows, dtype=dtype)
        out["time"] = self.data[: self.rows, 0]
        for v in chosen:
            out[v.full] = self.data[: self.rows, index[v.full]]
        return out

    def _read_back(self, order=None) -> np.ndarray:
        chosen = list(order) if order is not None else self.order
        index = {v.full: 1 + i for i, v in enumerate(self.order)}
        dtype = [("time", np.float64)] + [(v.full, TYPES[v.type].dtype) for v in chosen]
        out = np.zeros(self.written, dtype=dtype)
        if self.written:
            data = np.loadtxt(self.path, delimiter=",", skiprows=1, ndmin=2, dtype=np.float64)
            out["time"] = data[:, 0]
            for v in chosen:
                out[v.full] = data[:, index[v.full]]
        return out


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


#: The packages whose versions a run records (what can change its numbers).
PACKAGES = ("quadtrack", "fmpy", "pythonfmu", "numpy", "scipy", "filterpy", "PyYAML", "lxml")


@functools.cache
def versions() -> dict:
    """Python, the platform, the packages of :data:`PACKAGES` and, when quadtrack runs from a
    git checkout, its commit (``+dirty`` with uncommitted changes)."""
    out = {"python": sys.version.split()[0], "platform": platform.platform()}
    for package in PACKAGES:
        try:
            out[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            out[package] = None
    out["quadtrack_commit"] = _git_commit(Path(__file__).resolve().parents[2])
    return out


def _git_commit(folder: Path) -> str | None:
    import subprocess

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


def portable_path(path, config_dir: Path | None = None) -> str:
    """``path`` as it means something on another machine: ``archive!member`` for a file
    extracted from an archive, else relative to the working directory, else to the config's
    folder."""
    from ..fmi.archive import origin

    found = origin(path)
    if found is not None:
        return f"{portable_path(found[0], config_dir)}!{found[1]}"
    path = Path(path).resolve()
    try:
        return path.relative_to(Path.cwd().resolve()).as_posix()
    except ValueError:
        pass
    if config_dir is not None:
        return Path(os.path.relpath(path, Path(config_dir).resolve())).as_posix()
    return path.as_posix()


def config_hash(system) -> str:
    """SHA-256 of the resolved config (after extends, include and overrides)."""
    import hashlib

    text = json.dumps(json_value(system.resolved), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def fmu_info(system, config_dir: Path | None = None) -> dict:
    from ..fmi.archive import file_hash

    info = {}
    for comp in system.components:
        d = comp.description
        info[comp.name] = {
            "fmu": portable_path(comp.fmu, config_dir),
            "sha256": file_hash(comp.fmu),
            "modelName": d.modelName,
            "guid": d.guid,
            "version": d.version,
            "generationTool": d.generationTool,
            "generationDateAndTime": d.generationDateAndTime,
        }
    return info


def _portable_config(system, config_dir) -> dict:
    """The resolved config with its FMU file paths made portable (model names stay)."""
    resolved = dict(system.resolved)
    components = resolved.get("components")
    if isinstance(components, dict):
        resolved["components"] = {
            name: {**spec, "fmu": portable_path(spec["fmu"], config_dir)}
            if isinstance(spec, dict) and Path(str(spec.get("fmu", ""))).is_absolute()
            else spec
            for name, spec in components.items()
        }
    return resolved


def write_run_json(path: str | Path, system, info: dict) -> None:
    exp = system.experiment
    source = system.source
    config_dir = None if source.startswith("<") else Path(source).resolve().parent
    record = {
        "config": source if source.startswith("<") else portable_path(source),
        "config_sha256": config_hash(system),
        "resolved": _portable_config(system, config_dir),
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
        "fmus": fmu_info(system, config_dir),
        "warnings": list(system.warnings),
        "sections": {k: getattr(v, "as_dict", lambda v=v: v)() for k, v in system.sections.items()},
        **info,
    }
    write_json(path, record)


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
