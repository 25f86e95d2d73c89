"""A general FMI 2.0 / 3.0 co-simulation master: config -> resolved system -> algorithm ->
observers -> results.

::

    from orchestrator import load, run, simulate, simulate_single
    result = run("system.yaml", stop=5.0, set={"plant.m": 0.7})   # numpy structured array
    system = load("system.yaml")                    # checked, nothing instantiated
    result, info = simulate(system, out="runs/x")   # result.csv and run.json in runs/x
    single = simulate_single("Plant.fmu", stop_time=1.0)

It takes anyone's FMUs (files, or names a caller resolves to files) and knows no model:
the packages below are one concern each, and each imports only the ones before it:

* :mod:`orchestrator.errors`, :mod:`orchestrator.problems`: the error hierarchy, the
  collector of input problems;
* :mod:`orchestrator.fmi`: FMU archives, the FMI types, one slave per FMU (FMI 2.0 or 3.0)
  and the in-process model slave;
* :mod:`orchestrator.structure`: the resolved system (frozen dataclasses);
* :mod:`orchestrator.ssp`: SSP 1.0 in and out;
* :mod:`orchestrator.config`: YAML or SSP -> checked :class:`~orchestrator.structure.System`;
* :mod:`orchestrator.engine`: the execution (algorithms on integer ticks, observers,
  manipulators, signals);
* :mod:`orchestrator.simulation`, :mod:`orchestrator.single`: the entry functions.

The names here are imported on first use, so that ``import orchestrator`` costs nothing.
"""

_PUBLIC = {
    "load": "orchestrator.config",
    "run": "orchestrator.simulation",
    "simulate": "orchestrator.simulation",
    "simulate_single": "orchestrator.single",
}
__all__ = list(_PUBLIC)


def __getattr__(name):
    if name in _PUBLIC:
        import importlib

        return getattr(importlib.import_module(_PUBLIC[name]), name)
    raise AttributeError(f"module 'orchestrator' has no attribute {name!r}")
