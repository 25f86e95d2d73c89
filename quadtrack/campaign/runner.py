"""One run of a campaign, as a task for a worker process.

:func:`make_tasks` turns run indices into tasks: plain dicts (picklable, no open files) that
carry everything a worker needs: the merged base config as data, the run's ``--set`` list,
the mission settings, the base fingerprint and, with ``save_runs``, the run's output folder.
:func:`execute_run` runs one whole co-simulation from a task and returns its record; FMUs are
loaded once per worker process and stay loaded (:mod:`orchestrator.fmi.slave`).
"""

from __future__ import annotations

import os
import socket
import time
from pathlib import Path

from orchestrator.engine.results import json_value, write_json
from orchestrator.errors import CosimError

from ..mission.spec import MissionSpec
from .spec import Campaign

# The keys a record copies from its task (what the run was; the rest is what it gave).
TASK_KEYS = ("index", "seed", "params", "set", "command", "fingerprint", "in_process")


def error_text(error: BaseException) -> str:
    """The message of ``error`` on one line (`` / `` between its lines), or its type name."""
    return " / ".join(str(error).splitlines()) or type(error).__name__


def make_tasks(
    campaign: Campaign, indices, out: Path | None = None, in_process: bool | None = None
) -> list[dict]:
    """The tasks of the runs ``indices``; with ``out``, each run writes ``out/runs/<index>``;
    ``in_process`` (default: the campaign's) runs the project's models without FMI."""
    tasks = []
    for index in indices:
        spec = campaign.run_spec(index)
        spec["command"] = campaign.command(spec["set"])
        spec["config"] = campaign.base_data
        spec["base"] = str(campaign.base)
        spec["mission"] = campaign.mission
        spec["fingerprint"] = campaign.fingerprint
        spec["in_process"] = campaign.in_process if in_process is None else bool(in_process)
        spec["out"] = str(out / "runs" / f"{index:05d}") if out is not None else None
        tasks.append(spec)
    return tasks


def execute_run(task: dict) -> dict:
    """Run one co-simulation (``task`` from :func:`make_tasks`) and return its record.

    With ``task["in_process"]`` the project's models run as in-process slaves
    (:func:`quadtrack.project.simulate`: the same numbers to the last bit, no FMI
    crossings); foreign FMUs still run through FMI. The record: the task's
    :data:`TASK_KEYS`, ``status``, ``error``, ``metrics`` (every mission metric, as JSON
    data: NaN as null), ``wall_time`` [s] and ``worker`` (``host:pid``). Never raises for a
    run that fails: the record has ``status`` ``invalid`` (the config was refused),
    ``failed`` (the run or its metrics failed) and the one-line ``error``.
    """
    from orchestrator.simulation import write_outputs

    from ..mission.metrics import mission_metrics
    from ..project import load, simulate

    started = time.perf_counter()
    record = {k: task.get(k) for k in TASK_KEYS}
    record.update(status="ok", error="", metrics={}, in_process=bool(task.get("in_process")))
    try:
        system = load(task["config"], task["set"])
    except CosimError as error:
        record.update(status="invalid", error=error_text(error).replace("<dict>", task["base"]))
    else:
        out = task.get("out")
        try:
            result, info = simulate(system, in_process=task.get("in_process", False))
            if out:
                write_outputs(out, system, result, info)
            metrics = mission_metrics(result, MissionSpec.from_dict(task["mission"]))
            record["metrics"] = json_value(metrics)
            if out:
                write_json(Path(out) / "metrics.json", record["metrics"])
        except Exception as error:  # noqa: BLE001 - any failure is this run's, not the campaign's
            message = error_text(error)
            if not isinstance(error, CosimError):
                message = f"{type(error).__name__}: {message}"
            record.update(status="failed", error=message)
            partial = getattr(error, "result", None)
            if out and partial is not None:
                write_outputs(out, system, partial, {"status": "failed", "message": message})
    record["wall_time"] = time.perf_counter() - started
    record["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return record
