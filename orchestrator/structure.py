"""The resolved system (libcosim's ``system_structure``): frozen dataclasses that
:func:`orchestrator.config.load` produces once everything is checked."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


@dataclass(frozen=True)
class Experiment:
    start: float
    stop: float
    step: float
    ticks: int  # number of base steps from start to stop
    seed: int
    algorithm: str
    init_iterations: int
    init_tolerance: float
    step_timeout: float | None = None  # wall seconds per base step (watchdog), None: off

    def time(self, tick: int) -> float:
        """Simulated time of ``tick`` (never accumulated: no drift)."""
        return self.start + tick * self.step

    @property
    def endless(self) -> bool:
        """``stop: .inf``: the run goes on until it is stopped (``ticks`` is then the bound
        of the loop, :data:`orchestrator.config.checks.MAX_TICKS`)."""
        return self.stop == float("inf")

    @property
    def stop_time(self) -> float | None:
        """The stop time the FMUs are told: None (not defined) for an endless run."""
        return None if self.endless else self.stop


@dataclass(frozen=True)
class Variable:
    component: str
    name: str
    type: str
    causality: str
    variability: str
    reference: int
    items: tuple = ()  # an Enumeration's (name, value) pairs
    unit: str = ""  # its unit (of the variable or its declared type), "" if none
    low: float | int | None = None  # its min (of the variable or its declared type)
    high: float | int | None = None  # its max

    @property
    def full(self) -> str:
        return f"{self.component}.{self.name}"


@dataclass(frozen=True)
class Component:
    name: str
    fmu: Path
    multiple: int
    values: tuple[tuple[str, Any], ...]  # parameters and start values, in order
    variables: dict = field(compare=False, repr=False)  # name -> Variable
    description: Any = field(compare=False, repr=False)  # fmpy ModelDescription


@dataclass(frozen=True)
class Connection:
    source: Variable
    target: Variable
    factor: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True)
class Binding:
    """One component parameter a system parameter sets: ``target = factor value + offset``
    (factor and offset on Reals only)."""

    target: Variable
    factor: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True)
class SystemParameter:
    """A value set once per system and bound to the components' own parameters (SSP 1.0's
    system parameter connector and its parameter bindings; docs/config.md, "System
    parameters")."""

    name: str
    type: str  # the FMI type of the first bound parameter
    value: Any
    unit: str  # "" if none
    description: str
    bindings: tuple[Binding, ...]


@dataclass(frozen=True)
class Event:
    tick: int
    end_tick: int | None  # None: the value stays
    variable: Variable
    value: Any
    connected: bool  # an input fed by a connection: the event overrides the connection


@dataclass(frozen=True)
class System:
    source: str
    experiment: Experiment
    components: tuple[Component, ...]
    connections: tuple[Connection, ...]
    record: tuple[Variable, ...]
    record_every: int  # ticks between recorded rows
    events: tuple[Event, ...]
    warnings: tuple[str, ...]
    resolved: dict = field(compare=False, repr=False)  # the merged config, as data
    # Extra top-level sections (e.g. ``mission:``), checked by the Section given to load():
    # name -> what its check returned.
    sections: dict = field(default_factory=dict, compare=False)
    # The system parameters (``parameters:``); their bound values are in the components'.
    parameters: tuple[SystemParameter, ...] = ()

    def component(self, name: str) -> Component:
        return next(c for c in self.components if c.name == name)


@dataclass(frozen=True)
class Section:
    """An extra top-level config section that the caller of :func:`orchestrator.config.load`
    understands (the core knows none).

    ``check(raw, components, problems)`` validates the raw value at load time against the
    resolved components (name -> :class:`Component`, or None where its FMU failed to load),
    records problems with ``problems.add(path, message)`` and returns the section's value;
    ``after_run(value, system, result, out)``, if given, runs after a completed run that
    writes to the folder ``out`` (e.g. metrics and figures); ``columns(value)``, if given,
    returns the ``comp.var`` columns of the result that ``after_run`` reads (checked at load
    against ``record``, so that a run never fails after its end for a column it did not
    record); ``outputs``: the file names (globs) ``after_run`` writes, removed from the output
    folder when a new run starts there (no stale file of an earlier run beside a new result).
    """

    check: Any
    after_run: Any = None
    columns: Any = None
    outputs: tuple = ()
