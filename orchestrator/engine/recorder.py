"""The recorder (libcosim's time-series observer): the result rows of a run, kept in memory or
streamed to ``result.csv``; the default observer of :func:`orchestrator.simulation.simulate`.

:class:`ResultRows` fills one preallocated float64 array, a row every ``every`` ticks,
straight from the ctypes arrays of the components' batched gets (numpy views, no copy per
value): the batch plan orders each get so that the recorded variables come first
(:mod:`orchestrator.engine.plan`). ``result()`` turns the rows recorded so far into a
structured array with ``time`` and one ``component.variable`` column per recorded variable
(float64, int64 or bool), the shape fmpy uses.

Streaming (``stream=path``, what ``simulate(out=...)`` uses): the header is written when the
run is set up (after instantiation) and the rows are appended in blocks of one simulated
second (at least one row, at most :data:`BLOCK_BYTES` of numbers and of text), each block
written whole to an unbuffered file, so a crash (even ``kill -9``) loses at most the last
block and never leaves half a line. A failed write (a full disk) is cut back to the last
whole line and raised as :class:`orchestrator.errors.WriteError` (``<file>: cannot write:
<OS reason>``). Memory stays flat (one block); at the end ``result()`` reads the file back
(``%.17g`` round-trips every float64 exactly). The bytes are those
:func:`orchestrator.engine.results.write_csv` would write for the same result: both format
with :func:`orchestrator.engine.results.format_rows`.

Memory budget: the result is returned in memory (``simulate``), streamed or not, when it
fits in :data:`MEMORY_BUDGET` bytes (rows x columns x 8). A run not streamed whose result
would not fit, or that has no end (``stop: .inf``), is refused before any FMU loads
(:func:`check_budget`); a streamed one is *streaming-only* (:func:`holds_result` false): its
rows go to the file and nothing of them stays in memory (``Recorder(keep=False)``:
``result()`` is None), so an endless run can go on for hours in the memory of one block.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..errors import ConfigError, WriteError
from ..fmi.types import TYPES
from .observers import Observer
from .results import format_rows, header
from .signals import deferred

#: Bytes a streamed block may take, as float64 numbers and as CSV text (at most 25 bytes a
#: value: ``%.17g`` of a negative float64 with a 3-digit exponent, and its comma).
BLOCK_BYTES = 64 * 2**20
#: Bytes the result of one run may take in memory (float64 rows of time + every column).
MEMORY_BUDGET = 2 * 2**30


def result_bytes(system) -> int:
    """Bytes the whole result of ``system`` would take in memory (float64 rows)."""
    rows = system.experiment.ticks // system.record_every + 1
    return rows * (1 + len(system.record)) * 8


def holds_result(system) -> bool:
    """Whether the run's result is kept and returned in memory: a run with an end whose
    result fits in :data:`MEMORY_BUDGET` (else a streamed run is streaming-only)."""
    return not system.experiment.endless and result_bytes(system) <= MEMORY_BUDGET


def check_budget(system, streamed: bool = False) -> None:
    """Refuse (``ConfigError``, one line) a run not ``streamed`` whose result would not fit
    in :data:`MEMORY_BUDGET` or that has no end; a streamed run is never refused (it is
    streaming-only when the result would not fit: :func:`holds_result`)."""
    if streamed:
        return
    exp = system.experiment
    if exp.endless:
        raise ConfigError("experiment: a run without an end (stop: .inf) streams its result: "
                          "give it an output folder (out=...)")  # fmt: skip
    rows = exp.ticks // system.record_every + 1
    size = result_bytes(system)
    if size > MEMORY_BUDGET:
        raise ConfigError(
            f"experiment: the result would hold {rows} rows x {1 + len(system.record)} "
            f"columns = {size / 2**30:.3g} GiB, over the memory budget of "
            f"{MEMORY_BUDGET / 2**30:g} GiB: raise record.interval or lower experiment.stop "
            "(or record fewer variables)"
        )


class ResultRows:
    """The rows of one run: a preallocated block, kept in memory or streamed to a CSV file
    (see the module docstring)."""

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
        opened: bool = False,
        block: float = 1.0,
    ):
        """``columns``: recorded Variables in column order; ``slices``: ``(view, first,
        last)`` with ``view`` a numpy view of a get batch's values whose first entries are the
        columns ``first:last``; ``rows``: how many rows the run records at most, one every
        ``every`` ticks of ``step`` seconds from ``start``. With ``stream``, rows go to that
        CSV file in blocks of ``block`` simulated seconds (``order``: the file's column
        order, default ``columns``; ``opened``: the file holds its header already)."""
        self.columns = list(columns)
        self.slices = list(slices)
        self.every = every
        self.start = start
        self.step = step
        self.rows = 0  # rows in ``data`` (the block not yet written, when streaming)
        self.written = 0  # rows already in the file
        self.copy = None  # record(row address, time): a compiled copy of the slices (use)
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
        second = int(min(block / (every * step) + 1e-9, rows))  # a block: ``block`` seconds
        by_size = BLOCK_BYTES // (25 * (1 + len(self.columns)))  # the text is the larger
        self.capacity = max(1, min(rows, second, by_size))
        self.data = np.zeros((self.capacity, 1 + len(self.columns)))
        self.offset = 0  # bytes of whole lines in the file
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            if opened:  # the header is there already (write_header): append after it
                self._fd = os.open(self.path, os.O_WRONLY)
                self.offset = os.lseek(self._fd, 0, os.SEEK_END)
            else:
                self._fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        except OSError as error:
            raise WriteError(self.path, error) from None
        if not opened:
            self._write(header(["time", *(v.full for v in self.order)]).encode())

    def use(self, copy) -> None:
        """Fill rows with ``copy(row address, time)`` (the compiled loop's copy of the
        slices: the same values) instead of numpy's slice assignments."""
        self.copy = copy
        self._base, self._stride = self.data.ctypes.data, self.data.strides[0]

    def record(self, tick: int) -> None:
        if self.copy is not None:
            self.copy(self._base + self.rows * self._stride, self.start + tick * self.step)
        else:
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
            return self.read_back(order)
        index = {v.full: 1 + i for i, v in enumerate(self.columns)}
        chosen = list(order) if order is not None else self.columns
        dtype = [("time", np.float64)] + [(v.full, TYPES[v.type].dtype) for v in chosen]
        out = np.zeros(self.rows, dtype=dtype)
        out["time"] = self.data[: self.rows, 0]
        for v in chosen:
            out[v.full] = self.data[: self.rows, index[v.full]]
        return out

    def read_back(self, order=None) -> np.ndarray:
        """The rows of the (closed) streamed file as a structured array."""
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


class Recorder(Observer):
    """The default observer: the system's ``record:`` variables every ``record_every`` ticks
    (a :class:`ResultRows`, streamed to ``stream`` when given), from the first row after
    initialization to the end of the run, whatever ended it."""

    def __init__(self, stream: str | Path | None = None, keep: bool = True, block: float = 1.0):
        """``keep`` false (streamed runs only): streaming-only, :meth:`result` is None and
        nothing is read back from the file; ``block``: simulated seconds of rows written at
        once (a paced run writes smaller blocks, each a shorter pause of the loop)."""
        self.stream = stream
        self.keep = keep or stream is None
        self.block = block
        self.rows: ResultRows | None = None  # made in setup (the batches exist then)
        self.opened = False  # the header written (write_header)
        self.plan = None

    def write_header(self, system) -> None:
        """Write ``result.csv``'s header now, before any FMU is instantiated (a run that
        fails or hangs in instantiation still leaves a result file with its columns)."""
        if self.stream is None:
            return
        path = Path(self.stream)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(header(["time", *(v.full for v in system.record)]).encode())
        except OSError as error:
            raise WriteError(path, error) from None
        self.opened = True

    def setup(self, run) -> None:
        system, exp = run.system, run.system.experiment
        self.interval = system.record_every
        self.order = system.record
        self._refresh = run.refresh
        self._run = run
        self.plan = run.plan
        self.rows = ResultRows(
            run.plan.columns,
            run.plan.slices,
            exp.ticks // system.record_every + 1,
            system.record_every,
            exp.start,
            exp.step,
            stream=self.stream,
            order=system.record,
            opened=self.opened,
            block=self.block,
        )

    def simulation_initialized(self, tick: int) -> None:
        copy = self._run.row_recorder(self.rows.slices)  # the loop is chosen by now
        if copy is not None:
            self.rows.use(copy)
        self.step_complete(tick)

    def step_complete(self, tick: int) -> None:
        self._refresh(tick)  # the outputs read on recorded ticks only
        self.rows.record(tick)

    def simulation_ended(self, tick: int, failure: BaseException | None) -> None:
        if self.rows is None:
            return
        if failure is not None and not self.rows.count() and not self.rows.rows:
            # initialization failed once every output was read (in exitInitializationMode,
            # or a NaN after it): the row of the initial state as read, without calling an
            # FMU again (it may have hung or failed)
            if self.plan is not None and getattr(self.plan, "initial_read", False):
                self.rows.record(0)
        self.rows.close()

    def count(self) -> int | None:
        """Rows kept so far (None before setup)."""
        return None if self.rows is None else self.rows.count()

    def result(self, order=None) -> np.ndarray | None:
        """The rows kept as a structured array, columns in ``order`` (default: the
        system's record), or None before setup or when streaming-only (the file is closed
        then, the rows it holds are the result)."""
        if self.rows is None:
            return None
        if not self.keep:
            self.rows.close()
            return None
        return self.rows.result(order or self.order)
