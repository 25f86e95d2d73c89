"""quadtrack's layer over the co-simulation core: its own models and its mission.

The core (:mod:`orchestrator.config`, :mod:`orchestrator.simulation`, ...) knows FMU files
only. This module passes it what quadtrack adds:

* ``MODELS``: a component's ``fmu:`` may name one of the project's models (``Quadrotor``,
  ``Camera``, ...); it resolves to ``build/fmus/<Model>.fmu`` (with ``fmi=3``: the FMI 3.0
  build, ``build/fmi3/<Model>.fmu``), built on demand from the sources in ``fmus/``
  (content-hash cached);
* ``SECTIONS``: the ``mission:`` section (roles, metrics and figures after a run);
* in-process slaves: with ``in_process=True`` every component whose FMU is one of the
  project's models runs its pure model class directly (:class:`ModelSlave`, which reports
  the models' own :class:`fmus.model.ModelError` by its message), with the same execution,
  the same numbers to the last bit, and no FMI crossings; other FMUs still run through FMI;
* ``ENVIRONMENT``: what the project's FMUs read while they are instantiated, to know that
  our master hosts them (``fmus.fmi.binding.MASTER_ENVIRONMENT``: they then report a
  failure through the log only, which the master reads; docs/fmus.md);
* the provenance in ``run.json``: the checkout's commit (:mod:`quadtrack.provenance`).

``quadtrack.load``, ``quadtrack.run``, ``quadtrack.simulate`` and
``quadtrack.simulate_single`` are the functions of this module.
"""

from __future__ import annotations

import functools
import time

from orchestrator import config as core_config
from orchestrator import simulation as core
from orchestrator.fmi.model_slave import ModelSlave
from orchestrator.structure import Section

from .live.report import mission_after_run
from .mission.outputs import SECTION as MISSION
from .provenance import provenance

#: The ``mission:`` section: checked at load; after a run its metrics, figures and
#: report.html (quadtrack.live.report).
SECTIONS = {"mission": Section(MISSION.check, mission_after_run)}


def environment() -> dict[str, str]:
    """What the project's FMUs read while they are instantiated (see the module docstring)."""
    from fmus.fmi.binding import MASTER_ENVIRONMENT

    return {MASTER_ENVIRONMENT: "1"}


def models(fmi: int = 2) -> dict:
    """The project's model names, each -> a function that returns its up-to-date FMU (of FMI
    version ``fmi``: 2 or 3)."""
    from fmus import MODELS
    from fmus.fmi.build import fmu_path

    return {name: functools.partial(fmu_path, name, fmi=fmi) for name in MODELS}


def model_class(name: str):
    """The pure model class of the project's model ``name``."""
    from fmus import model_class as project_model_class

    return project_model_class(name)


def in_process_slave(component):
    """A :class:`ModelSlave` of ``component`` if its FMU is one of the project's, else None."""
    from fmus import MODELS
    from fmus.model import ModelError

    name = component.description.modelName
    if name not in MODELS:
        return None
    return ModelSlave(component.name, model_class(name)(), component.description,
                      model_errors=(ModelError,))  # fmt: skip


def load(config, overrides=None, fmi: int = 2, **updates):
    """:func:`orchestrator.config.load` with the project's models (their FMI ``fmi`` builds)
    and sections."""
    return core_config.load(config, overrides, models=models(fmi), sections=SECTIONS, **updates)


def simulate(
    system, out=None, progress=None, logging: bool = True, in_process: bool = False,
    hard_exit=None, observers=(), manipulators=(), loop=None, block: float = 1.0,
):  # fmt: skip
    """Run a loaded system (``orchestrator.simulation.simulate`` with the mission section,
    the project's environment and provenance); ``in_process``: the project's models without
    FMI (see the module docstring); ``observers``, ``manipulators``: a user's, after the
    recorder and the event scheduler (docs/extending.md); ``loop``: ``"python"`` forces the
    master's Python loop (``orchestrator.engine.native``); ``block``: simulated seconds of
    rows streamed at once."""
    slaves = in_process_slave if in_process else None
    return core.simulate(
        system, out, progress, logging, slaves=slaves, sections=SECTIONS, hard_exit=hard_exit,
        observers=observers, manipulators=manipulators, environment=environment(),
        provenance=provenance, loop=loop, block=block,
    )  # fmt: skip


def simulate_single(fmu, stop_time: float, *arguments, **options):
    """:func:`orchestrator.single.simulate_single` (the same arguments) of one FMU, hosted as
    our master hosts the project's FMUs (their failures through the log: see the module
    docstring)."""
    from orchestrator.single import simulate_single as core_single

    return core_single(fmu, stop_time, *arguments, environment=environment(), **options)


def run(
    config, out=None, set=None, progress=None, in_process: bool = False, fmi: int = 2,
    **overrides,
):  # fmt: skip
    """Load, check and run ``config`` (the project's models from their FMI ``fmi`` builds);
    return the structured result array.

    >>> result = run("configs/paper.yaml", stop=2.0, set={"uav.m": 0.7})  # doctest: +SKIP
    """
    system = load(config, set, fmi, **overrides)
    result, _info = simulate(system, out=out, progress=progress, in_process=in_process)
    return result


def export_ssp(config, path, overrides=None, fmi: int = 2, **updates):
    """Load ``config`` like :func:`load` and write it as an SSP 1.0 archive at ``path``."""
    return write_ssp(load(config, overrides, fmi, **updates), path)


def write_ssp(system, path):
    """A loaded system as an SSP 1.0 archive at ``path``, generated by quadtrack."""
    from orchestrator.ssp.writer import export_ssp as write

    return write(system, path, generation_tool="quadtrack")


def validate_fmus(build_dir=None, run_seconds: float = 0.1, fmi: int = 2) -> list[dict]:
    """Build every FMU (of FMI version ``fmi``), validate its model description with fmpy
    and run it alone briefly."""
    from fmpy.validation import validate_fmu

    from fmus.fmi.build import build_all
    from orchestrator.errors import CosimError

    rows = []
    for result in build_all(build_dir, fmi=fmi):
        problems = validate_fmu(str(result.path))
        started = time.perf_counter()
        try:
            simulate_single(result.path, stop_time=run_seconds, step=1e-3, outputs=[])
            run = "ok"
        except CosimError as error:
            run = f"failed: {error}"
        rows.append(
            {
                "model": result.model_name,
                "problems": problems,
                "run": run,
                "seconds": time.perf_counter() - started,
                "path": str(result.path),
            }
        )
    return rows


__all__ = [
    "load", "run", "simulate", "simulate_single", "export_ssp", "models", "model_class",
    "SECTIONS",
]  # fmt: skip
