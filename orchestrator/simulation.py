"""The core's entry functions: ``simulate(system)`` and ``run(config) -> result`` (fmpy's
``simulate_fmu`` shape).

>>> result = run("system.yaml", stop=2.0, set={"plant.m": 0.7})   # doctest: +SKIP
>>> result["time"], result["plant.z"]                             # doctest: +SKIP

``config`` is a YAML or SSP path or a dict; ``overrides`` are experiment keys (``start``,
``stop``, ``step``, ``seed``, ``algorithm``, ...); ``set`` holds ``comp.var`` (or any dotted
key) overrides, as a dict or a list of ``"comp.var=value"`` strings. With ``out``, the result
is streamed to ``<out>/result.csv`` and ``<out>/run.json`` is written, also when the run fails
or is interrupted (then with what was recorded until then). After a completed run, each
config section with an ``after_run`` hook (:class:`orchestrator.structure.Section`) writes its
outputs into ``out`` too.

One run per output folder at a time: ``simulate`` holds an exclusive lock on ``<out>/.lock``
(``fcntl.flock``, released when the run ends or its process dies); a second run on the same
folder is refused at once (:class:`FolderBusy`, exit status 2) and writes nothing there.
``run.json`` is written before the instances are terminated and freed (and again if the
cleanup changed the status); what was written is in ``info["outputs"]`` (and on a raised
error's ``.outputs``): ``{"result.csv": rows or None, "run.json": bool}``.

Observers and manipulators (:mod:`orchestrator.engine.observers`): ``simulate`` runs the
recorder (:class:`orchestrator.engine.recorder.Recorder`) and the scheduler of the config's
events (:class:`orchestrator.engine.manipulators.EventScheduler`), then the ones given in
``observers`` and ``manipulators``, in order (``docs/extending.md``).

These functions know FMU files only; an application passes what it adds: model names
(``load(models=...)``), config sections, in-process slaves, the environment its FMUs read
while they are instantiated and the provenance it records in ``run.json``.
"""

from __future__ import annotations

import os
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from .config.checks import load
from .engine.execution import Execution
from .engine.manipulators import EventScheduler
from .engine.observers import Progress
from .engine.recorder import MEMORY_BUDGET, Recorder, check_budget, holds_result
from .engine.results import write_csv
from .engine.run_record import write_run_json
from .errors import CosimError, SimulationError, WriteError

#: Ticks between calls of ``simulate``'s ``progress(tick)``.
PROGRESS_TICKS = 2000


class FolderBusy(CosimError):
    """Another run holds the output folder's lock."""

    exit_status = 2


class OutputFolderError(WriteError):
    """The output folder given cannot be made or opened (bad input: exit status 2)."""

    exit_status = 2


@contextmanager
def folder_lock(out: Path):
    """Hold the exclusive lock of ``out`` (``<out>/.lock``, with the holder's pid) or raise
    :class:`FolderBusy` at once. Nothing else is written to ``out`` here."""
    import fcntl

    try:
        out.mkdir(parents=True, exist_ok=True)
        fd = os.open(out / ".lock", os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as error:  # a folder that cannot be made is bad input (exit status 2)
        raise OutputFolderError(out, error, "cannot create the output folder") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip() or "?"
            raise FolderBusy(
                f"{out}: another run is writing to this folder (pid {holder})"
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        os.close(fd)  # releases the lock (so does the end of the process)


def write_outputs(out: str | Path, system, result, info: dict, csv: bool = True,
                  provenance=None) -> None:  # fmt: skip
    """``result.csv`` (unless ``csv`` is false: it was streamed during the run) and
    ``run.json``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if result is not None and csv:
        write_csv(out / "result.csv", result)
    write_run_json(out / "run.json", system, info, provenance)


def simulate(
    system, out=None, progress=None, logging: bool = True, slaves=None, sections=None,
    hard_exit=None, observers=(), manipulators=(), environment=None, provenance=None,
    loop=None, block: float = 1.0,
):  # fmt: skip
    """Run a loaded :class:`orchestrator.structure.System`; returns ``(result, info)``.

    ``progress(tick)``: called every :data:`PROGRESS_TICKS` ticks and at the end;
    ``slaves``: see :class:`orchestrator.engine.execution.Execution`; ``sections``: the
    :class:`Section` objects the system was loaded with (their ``after_run`` hooks run after
    a completed run with ``out``); ``hard_exit(status, message, outputs)``: a command line's
    end of a process stuck in native code (without it, a library caller gets the error and
    the stuck instance is abandoned); ``observers``, ``manipulators``: run after the
    recorder and the event scheduler; ``environment``: variables set while each FMU is
    instantiated; ``provenance()``: entries added to ``versions`` in ``run.json``; ``loop``:
    ``"python"`` forces the Python tick loop, ``"compiled"`` the C one (None: the C one where it
    can run, :mod:`orchestrator.engine.native`; ``info["loop"]`` says which ran);
    ``block``: simulated seconds of rows streamed to ``result.csv`` at once (a paced run
    takes smaller blocks: each write is a pause of the loop).

    A failure is raised with ``.result`` (the rows kept), ``.info`` and ``.outputs``."""
    check_budget(system, streamed=out is not None)
    extension = dict(observers=observers, manipulators=manipulators, environment=environment,
                     provenance=provenance, loop=loop, block=block)  # fmt: skip
    if out is None:
        return _simulate(system, None, progress, logging, slaves, sections, hard_exit,
                         **extension)  # fmt: skip
    out = Path(out)
    with folder_lock(out):
        remove_stale(out, sections)
        return _simulate(system, out, progress, logging, slaves, sections, hard_exit,
                         **extension)  # fmt: skip


#: What a run writes into its folder (besides its sections' outputs).
OUTPUTS = ("result.csv", "result.mat", "result.parquet", "run.json")


def remove_stale(out: Path, sections=None) -> None:
    """Remove what an earlier run left in ``out`` (its result, run.json and its sections'
    outputs), so that nothing of it stays beside the new result; other files stay."""
    patterns = [*OUTPUTS, *(p for section in (sections or {}).values() for p in section.outputs)]
    for pattern in patterns:
        for path in sorted(out.glob(pattern)):
            if path.is_file() or path.is_symlink():
                try:
                    path.unlink()
                except OSError as error:
                    raise WriteError(path, error, "cannot remove the earlier run's file") from None


def _simulate(system, out, progress, logging, slaves, sections, hard_exit, observers,
              manipulators, environment, provenance, loop, block):  # fmt: skip
    # with out, result.csv is streamed during the run (engine.recorder): a crash loses at
    # most the last block (one simulated second)
    outputs = {"result.csv": None, "run.json": False}
    keep = out is None or holds_result(system)  # else streaming-only: nothing held in memory
    recorder = Recorder(stream=None if out is None else out / "result.csv", keep=keep,
                        block=block)  # fmt: skip

    def report(info):
        info["rows"] = recorder.count()
        if out is not None:
            outputs["result.csv"] = info["rows"]
            write_run_json(out / "run.json", system, info, provenance)
            outputs["run.json"] = True

    watching = [recorder, *observers]
    if progress is not None:
        watching.append(Progress(progress, PROGRESS_TICKS))
    execution = Execution(
        system,
        observers=watching,
        manipulators=[EventScheduler(), *manipulators],
        slaves=slaves,
        logging=logging,
        environment=environment,
        report=report,
        hard_exit=None if hard_exit is None else lambda *a: hard_exit(*a, outputs),
        loop=loop,
    )
    try:
        recorder.write_header(system)
        info = execution.run()
    except BaseException as error:
        error.result = recorder.result()
        error.outputs = outputs
        if out is not None and system.experiment.endless and isinstance(error, KeyboardInterrupt):
            # a run without an end ends so: its sections' outputs from the streamed rows
            outputs["notes"] = _after_run(system, sections, _read_streamed(recorder, out), out)
        raise
    result = recorder.result()
    info["outputs"] = outputs
    if out is not None:
        failed = lambda name, error: _section_failed(  # noqa: E731
            name, error, system, info, report, result, outputs)
        outputs["notes"] = _after_run(system, sections, result, out, failed)
    return result, info


def _section_failed(name, error, system, info, report, result, outputs) -> BaseException:
    """A section's outputs failed after a completed run: ``run.json`` says so (status
    ``failed`` or ``interrupted``, phase ``outputs``); the error to raise, one line."""
    from .errors import Interrupted, describe_error

    if isinstance(error, OSError):  # a full disk while writing the section's outputs
        failure: BaseException = WriteError(error.filename or name, error)
    elif isinstance(error, KeyboardInterrupt):
        failure = error if isinstance(error, Interrupted) else Interrupted()
    elif isinstance(error, CosimError):
        failure = error
    elif isinstance(error, Exception):
        failure = SimulationError(f"{name}: after the run: {describe_error(error)}")
    else:
        return error
    status = "interrupted" if isinstance(failure, KeyboardInterrupt) else "failed"
    info.update(status=status, phase="outputs", message=f"{name}: {failure}")
    if isinstance(failure, Interrupted):
        info["signal"] = signal_name(failure.signum)
    report(info)
    failure.result, failure.info, failure.outputs = result, info, outputs
    return failure


def signal_name(signum: int) -> str:
    import signal

    return signal.Signals(signum).name


def _read_streamed(recorder: Recorder, out: Path):
    """The rows streamed to ``<out>/result.csv`` as a structured array, or None when they
    would not fit in the memory budget (or cannot be read)."""
    rows = recorder.count() or 0
    if recorder.rows is None or rows * (1 + len(recorder.order)) * 8 > MEMORY_BUDGET:
        return None
    try:
        return recorder.rows.read_back(recorder.order)
    except (OSError, ValueError):
        return None


def _after_run(system, sections, result, out: Path, failed=None) -> list[str]:
    """Each section's ``after_run`` hook (``result`` None: the run was streaming-only);
    returns the notes the hooks returned (what they wrote, or why they wrote nothing).
    ``failed(name, error)``: the error to raise when a hook fails (it says so in run.json)."""
    notes = []
    for name, section in (sections or {}).items():
        if section.after_run is not None and name in system.sections:
            try:
                note = section.after_run(system.sections[name], system, result, out)
            except BaseException as error:  # noqa: BLE001 - said in run.json, then raised
                if failed is not None:
                    raise failed(name, error) from None
                if isinstance(error, OSError):  # a full disk while writing the outputs
                    raise WriteError(error.filename or out, error) from None
                raise
            if note:
                notes.append(str(note))
    return notes


def run(
    config, out=None, set=None, progress=None, models=None, sections=None, **overrides
) -> np.ndarray:
    """Load, check and run ``config``; return the structured result array."""
    system = load(config, set, models=models, sections=sections, **overrides)
    result, _info = simulate(system, out=out, progress=progress, sections=sections)
    return result
