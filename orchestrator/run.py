"""The entry function: ``run(config, **overrides) -> result`` (fmpy's ``simulate_fmu`` shape).

>>> result = run("mission.yaml", stop=2.0, set={"plant.m": 0.7})   # doctest: +SKIP
>>> result["time"], result["plant.z"]                              # doctest: +SKIP

``config`` is a YAML path or a dict; ``overrides`` are experiment keys (``start``, ``stop``,
``step``, ``seed``, ``algorithm``, ...); ``set`` holds ``comp.var`` (or any dotted key)
overrides, as a dict or a list of ``"comp.var=value"`` strings. With ``out``, the result is
written to ``<out>/result.csv`` and ``<out>/run.json``, also when the run fails or is
interrupted (then with what was recorded until then).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import config as config_module
from .execution import Execution
from .observers import write_csv, write_run_json


def write_outputs(out: str | Path, system, result, info: dict) -> None:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if result is not None:
        write_csv(out / "result.csv", result)
    write_run_json(out / "run.json", system, info)


def simulate(system, out=None, progress=None, logging: bool = True):
    """Run a loaded :class:`orchestrator.config.System`; returns ``(result, info)``."""
    execution = Execution(system, logging=logging)
    try:
        result = execution.run(progress=progress)
    except BaseException as error:
        if out is not None:
            write_outputs(out, system, getattr(error, "result", None), execution.info)
        raise
    if out is not None:
        write_outputs(out, system, result, execution.info)
    return result, execution.info


def run(config, out=None, set=None, progress=None, **overrides) -> np.ndarray:
    """Load, check and run ``config``; return the structured result array."""
    system = config_module.load(config, set, **overrides)
    result, _info = simulate(system, out=out, progress=progress)
    return result
