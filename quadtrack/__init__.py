"""quadtrack: vision-based search and tracking of a ground target by a quadcopter, as FMUs
on the generic co-simulation master :mod:`orchestrator`.

::

    from quadtrack import load, run, simulate, simulate_single
    result = run("configs/paper.yaml", stop=5.0, set={"uav.m": 0.7})   # structured array
    system = load("configs/paper.yaml")                  # checked; no FMU instantiated
    result, info = simulate(system, out="runs/paper")    # result.csv, run.json, metrics, figures
    result, info = simulate(system, in_process=True)     # the pure models, no FMI: same bits

These are the core's functions with what quadtrack adds (:mod:`quadtrack.project`): its
models by name (``fmu: Quadrotor`` resolves to the built FMU), its ``mission:`` section
(metrics and figures after a run), its in-process slaves, the environment its FMUs read at
instantiation and its commit in ``run.json``. The mission is
:mod:`quadtrack.mission`, Monte Carlo campaigns :mod:`quadtrack.campaign`, the command line
:mod:`quadtrack.cli`. The names here are imported on first use.
"""

_PUBLIC = {
    "load": "quadtrack.project",
    "run": "quadtrack.project",
    "simulate": "quadtrack.project",
    "export_ssp": "quadtrack.project",
    "simulate_single": "quadtrack.project",
}
__all__ = list(_PUBLIC)


def __getattr__(name):
    if name in _PUBLIC:
        import importlib

        return getattr(importlib.import_module(_PUBLIC[name]), name)
    raise AttributeError(f"module 'quadtrack' has no attribute {name!r}")
