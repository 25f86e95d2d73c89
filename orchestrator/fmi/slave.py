"""One FMU instance, FMI 2.0 or 3.0: an adapter over fmpy's ``FMU2Slave``/``FMU3Slave``
(libcosim's "slave").

What differs between the versions is one row of :data:`orchestrator.fmi.versions.VERSIONS`
(function names, fmpy's class, the log callback, where the start and stop times go, the
arguments of ``doStep`` and of a batched get/set); this class is the same for both, so that
the execution, the batches and the recording are the same and one system mixes versions.
Value references are resolved once; ``set_values``/``get_values`` make one batched call per
type. Every failure is a :class:`SlaveError` naming the component, the FMI function of the
FMU's version and the messages the FMU logged (:mod:`orchestrator.fmi.protocol`).

Two facts about pythonfmu FMUs (measured; docs/fmus.md) shape this module:

* A pythonfmu shared library must stay loaded for the life of the process: unloading it
  (``fmi2FreeInstance`` followed by ``dlclose``, as fmpy's ``freeInstance`` does) and loading it
  again, or loading a second copy from another folder, crashes or fails to instantiate.
  :func:`orchestrator.fmi.archive.unpacked` therefore extracts each FMU once per process (keyed
  by content hash) and :meth:`Slave.free` frees the instance without unloading the library.
* After a fatal status nothing more may be called on the instance.

``environment``: variables set in ``os.environ`` while the FMU is instantiated only (and put
back as they were after), for FMUs that read their host from it; the core sets none itself.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from contextlib import contextmanager
from ctypes import c_size_t, c_void_p, cast
from pathlib import Path

from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2ValueReference

from ..errors import FmuError, one_line
from .archive import unpacked
from .protocol import ERROR, FATAL, Instance
from .types import NAMES, call, from_c, to_c
from .versions import fmi_version


def open_slave(name: str, fmu: str | Path, logging: bool = True,
               environment: Mapping[str, str] | None = None) -> Slave:  # fmt: skip
    """A :class:`Slave` of the FMU ``fmu`` (either version)."""
    return Slave(name, fmu, logging, environment)


class Slave(Instance):
    """One instance of an FMI 2.0 or 3.0 co-simulation FMU, named ``name`` in its system."""

    def __init__(self, name: str, fmu: str | Path, logging: bool = True,
                 environment: Mapping[str, str] | None = None):  # fmt: skip
        self.path = Path(fmu)
        self.folder, self.description = unpacked(self.path)
        version = self.description.fmiVersion
        try:
            super().__init__(name, fmi_version(version))
        except KeyError:
            raise FmuError(f"{self.path}: an FMI {version} FMU, expected 2.0 or 3.0") from None
        self.variables = {v.name: v for v in self.description.modelVariables}
        self.terminate_requested = False  # FMI 3.0: the FMU asked to end (we end at stop)
        self._logging = logging
        self._environment = dict(environment or {})
        self._times: tuple[float, float | None] = (0.0, None)
        self._step = None
        self._fmu = self.fmi.fmu_class(
            guid=self.description.guid,
            unzipDirectory=str(self.folder),
            modelIdentifier=self.description.coSimulation.modelIdentifier,
            instanceName=name,
        )

    # -- lifecycle -------------------------------------------------------------------------

    def instantiate(self) -> None:
        arguments = self.fmi.instantiate_arguments(self.log)
        self._callbacks = arguments  # the ctypes callback lives as long as the instance
        try:
            with _environment(self._environment):
                self._fmu.instantiate(loggingOn=self._logging, **arguments)
        except Exception:
            raise self.failure(self.fmi.instantiate, None, self.now) from None
        self.instantiated = True

    def _call(self, function: str, call, *args):
        if self.dead:
            raise self.failure(function, FATAL, self.now, "not called after a fatal status")
        try:
            return call(*args)
        except FMICallException as error:
            raise self.failure(function, error.status, self.now) from None
        except OSError as error:  # ctypes access violation and the like
            raise self.failure(function, FATAL, self.now, one_line(error)) from None

    def setup(self, start_time: float, stop_time: float | None = None) -> None:
        """FMI 2.0: ``fmi2SetupExperiment``; FMI 3.0 has no such call: the times are passed
        on entering initialization."""
        self._times = (start_time, stop_time)
        if self.fmi.setup is not None:
            self._call(self.fmi.setup, lambda: self._fmu.setupExperiment(
                startTime=start_time, stopTime=stop_time))  # fmt: skip

    def enter_initialization(self) -> None:
        start, stop = self._times
        times = {} if self.fmi.setup is not None else {"startTime": start, "stopTime": stop}
        self._call(self.fmi.enter_initialization,
                   lambda: self._fmu.enterInitializationMode(**times))  # fmt: skip

    def exit_initialization(self) -> None:
        before = len(self.messages)
        function = self.fmi.exit_initialization
        self._call(function, self._fmu.exitInitializationMode)
        # pythonfmu cannot return an error from exitInitializationMode: an FMU that logged an
        # error while initializing has failed to initialize.
        failed = [m for s, m in self.messages[before:] if s >= ERROR]
        if failed:
            raise self.failure(function, ERROR, self.now, one_line("; ".join(failed)))

    def do_step(self, time: float, step: float) -> None:
        step_once = self._step or self.stepper()
        function = self.fmi.do_step
        self._call(function, lambda: self.check(function, step_once(time, step), time))

    def terminate(self) -> None:
        if self.instantiated and not self.dead:
            self._call(self.fmi.terminate, self._fmu.terminate)

    def free(self) -> None:
        """Free the instance but keep the library loaded (see the module docstring)."""
        if self.instantiated and not self.dead:
            getattr(self._fmu, self.fmi.free)(self._fmu.component)
        self.instantiated = False

    # -- values ----------------------------------------------------------------------------

    def vr(self, name: str) -> int:
        return self.variables[name].valueReference

    def set_values(self, values: dict) -> None:
        """Set variables by name, one batched call per type."""
        for kind, names in _by_type(self.variables, values).items():
            batch = self.batch(kind, [self.vr(n) for n in names], setter=True)
            for i, name in enumerate(names):
                batch.values[i] = to_c(values[name], kind)
            self._call(batch.function, lambda b=batch: self.check(b.function, b.call(), self.now))

    def get_values(self, names) -> dict:
        """Read variables by name, one batched call per type."""
        out = {}
        for kind, chosen in _by_type(self.variables, names).items():
            batch = self.batch(kind, [self.vr(n) for n in chosen], setter=False)
            self._call(batch.function, lambda b=batch: self.check(b.function, b.call(), self.now))
            out.update((n, from_c(v, kind)) for n, v in zip(chosen, batch.values))
        return out

    # -- the master's hot path ---------------------------------------------------------------

    def batch(self, kind: str, refs: list[int], setter: bool) -> Batch:
        """A preallocated batched get or set of ``refs`` (after :meth:`instantiate`)."""
        return Batch(self, kind, refs, setter)

    def stepper(self):
        """``step(t, h) -> status``: the raw ``doStep`` of the FMU's version (after
        :meth:`instantiate`)."""
        raw = self._fmu._functions[self.fmi.do_step]
        self._step = self.fmi.stepper(raw, self._fmu.component, self)
        return self._step

    def native_step(self) -> tuple[str, int, int] | None:
        """``(major version, address of doStep, address of the instance)`` for a compiled
        loop that calls the FMU's C functions itself (:mod:`orchestrator.engine.native`);
        None before :meth:`instantiate` or after a fatal status."""
        if not self.instantiated or self.dead:
            return None
        raw = self._fmu._functions[self.fmi.do_step]
        return self.fmi.major, _address(raw), _pointer(self._fmu.component)


def _address(function) -> int:
    """The address of a ctypes function (the FMU's own C function)."""
    return cast(function, c_void_p).value


def _pointer(component) -> int:
    """fmpy's instance pointer (an int, as ctypes returns a ``c_void_p``) as an int."""
    return getattr(component, "value", component) or 0


@contextmanager
def _environment(values: Mapping[str, str]):
    """``values`` in ``os.environ`` for the ``with`` block, then as they were before."""
    saved = {name: os.environ.get(name) for name in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def _by_type(variables: dict, names) -> dict[str, list[str]]:
    """``names`` grouped by the FMI type of their variable (types in table order)."""
    groups: dict[str, list[str]] = {kind: [] for kind in NAMES}
    for name in names:
        groups[variables[name].type].append(name)
    return {kind: chosen for kind, chosen in groups.items() if chosen}


class Batch:
    """One batched ``fmi2Get<Type>``/``fmi2Set<Type>`` (``fmi3Get<Type>``/``fmi3Set<Type>``)
    on one slave, arrays preallocated.

    ``values`` is a ctypes array (index it, or view it with ``numpy.ctypeslib.as_array``);
    ``call()`` returns the raw FMI status (0 ok, 1 warning, 2 discard, 3 error, 4 fatal) and
    is the hot-path call of the master: no list is built and no wrapper runs. Build it after
    :meth:`Slave.instantiate`. Check a non-zero status with :meth:`Slave.check`. ``native``
    is ``(major version, address of the C function, address of the instance)``: what the
    compiled loop calls instead of ``call()`` (:mod:`orchestrator.engine.native`).
    """

    __slots__ = ("kind", "function", "n", "refs", "vr", "values", "call", "native")

    def __init__(self, slave: Slave, kind: str, refs: list[int], setter: bool):
        ctype, suffix = call(slave.description.fmiVersion, kind)
        self.kind = kind
        self.function = slave.fmi.accessor(setter, suffix)
        self.n = len(refs)
        self.refs = list(refs)
        self.vr = (fmi2ValueReference * self.n)(*refs)  # fmi3ValueReference: the same uint
        self.values = (ctype * self.n)()
        raw = slave._fmu._functions[self.function]
        # the count as a C size_t once (ctypes converts a Python int on every call)
        self.call = slave.fmi.batch_call(
            raw, slave._fmu.component, self.vr, c_size_t(self.n), self.values
        )
        self.native = (slave.fmi.major, _address(raw), _pointer(slave._fmu.component))
