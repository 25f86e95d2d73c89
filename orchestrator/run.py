"""The entry function: ``run(config, **overrides) -> result`` (fmpy's ``simulate_fmu`` shape).

>>> result = run("mission.yaml", stop=2.0, set={"plant.m": 0.7})   # doctest: +SKIP
>>> result["time"], result["plant.z"]                              # doctest: +SKIP

``config`` is a YAML path or a dict; ``overrides`` are experiment keys (``start``, ``stop``,
``step``, ``seed``, ``algorithm``, ...); ``set`` holds ``comp.var`` (or any dotted key)
overrides, as a dict or a list of ``"comp.var=value"`` strings. With ``out``, the result is
written to ``<out>/result.csv`` and ``<out>/run.json``, also when the run fails or is
interrupted (then with what was recorded until then); a config with a ``mission:`` section
also gets ``metrics.json`` and the paper's figures after a completed run.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from . import config as config_module
from .execution import Execution
from .observers import write_csv, write_run_json


def write_outputs(out: str | Path, system, result, info: dict, csv: bool = True) -> None:
    """``result.csv`` (unless ``csv`` is false: it was streamed during the run) and
    ``run.json``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if result is not None and csv:
        write_csv(out / "result.csv", result)
    write_run_json(out / "run.json", system, info)


def _json_safe(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None  # JSON has no NaN: a metric that does not apply is null
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_json_safe(v) for v in value]
    return value


def write_mission(out: str | Path, result: np.ndarray, mission: dict) -> dict:
    """Write ``metrics.json`` (and the figures, unless ``mission["figures"]`` is false)."""
    from .metrics import mission_metrics

    out = Path(out)
    metrics = mission_metrics(result, mission["roles"], mission["lock_radius"], mission["settle"])
    (out / "metrics.json").write_text(json.dumps(_json_safe(metrics), indent=2) + "\n")
    if mission["figures"]:
        from .figures import mission_figures

        mission_figures(result, out, mission["roles"])
    return metrics


def simulate(system, out=None, progress=None, logging: bool = True):
    """Run a loaded :class:`orchestrator.config.System`; returns ``(result, info)``."""
    # with out, result.csv is streamed during the run (observers.Recorder): a crash loses at
    # most the last simulated second
    stream = None if out is None else Path(out) / "result.csv"
    execution = Execution(system, logging=logging, stream=stream)
    try:
        result = execution.run(progress=progress)
    except BaseException as error:
        if out is not None:
            write_outputs(out, system, getattr(error, "result", None), execution.info, csv=False)
        raise
    if out is not None:
        write_outputs(out, system, result, execution.info, csv=False)
        if system.mission is not None:
            write_mission(out, result, system.mission)
    return result, execution.info


def run(config, out=None, set=None, progress=None, **overrides) -> np.ndarray:
    """Load, check and run ``config``; return the structured result array."""
    system = config_module.load(config, set, **overrides)
    result, _info = simulate(system, out=out, progress=progress)
    return result
