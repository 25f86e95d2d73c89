"""One FMU instance: an adapter over fmpy's ``FMU2Slave`` (libcosim's "slave").

Value references are resolved once; ``set_*``/``get_*`` take precomputed lists so that the
master makes one batched call per type. Every failure comes back as a :class:`SlaveError`
naming the component, the FMI function and the messages the FMU logged.

Two facts about pythonfmu FMUs (measured here; docs/fmus.md) shape this module:

* A pythonfmu shared library must stay loaded for the life of the process: unloading it
  (``fmi2FreeInstance`` followed by ``dlclose``, as fmpy's ``freeInstance`` does) and loading it
  again, or loading a second copy from another folder, crashes or fails to instantiate.
  :func:`orchestrator.fmi.archive.unpacked` therefore extracts each FMU once per process (keyed by
  content hash) and :meth:`Slave.free` frees the instance without unloading the library.
* After a fatal status nothing more may be called on the instance.

An FMI 3.0 FMU gets the same interface over fmpy's ``FMU3Slave``
(:class:`orchestrator.fmi.slave3.Slave3`; :func:`orchestrator.fmi.slave3.open_slave` picks the class
by the FMU's version), so that the execution, the batches and the recording are the same for
both versions and one system mixes them.
"""

from __future__ import annotations

import os
from ctypes import c_size_t
from pathlib import Path

from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Error,
    fmi2Fatal,
    fmi2ValueReference,
    fmi2Warning,
)
from fmpy.fmi2 import defaultCallbacks as _fmpy_callbacks

from ..errors import FmuError, SlaveError, one_line
from .archive import unpacked
from .types import NAMES, call, from_c, to_c

#: The environment variable the project's FMI adapter reads at instantiation (the master's
#: own name for it: the core imports nothing of the project).
MASTER_ENVIRONMENT = "QUADTRACK_MASTER"


class Slave:
    """One instance of an FMI 2.0 co-simulation FMU, named ``name`` in its system (of an FMI
    3.0 one: :class:`orchestrator.fmi.slave3.Slave3`)."""

    #: The prefix of the FMI functions named in errors, and the FMI major version served.
    prefix = "fmi2"

    def __init__(self, name: str, fmu: str | Path, logging: bool = True):
        self.name = name
        self.path = Path(fmu)
        self.folder, self.description = unpacked(self.path)
        self.variables = {v.name: v for v in self.description.modelVariables}
        self.messages: list[tuple[int, str]] = []
        self.dead = False  # a fatal status was returned: call nothing more
        self.instantiated = False
        self.now: float | None = None  # simulated time named in lifecycle errors
        self._logging = logging
        if self.description.fmiVersion[0] != self.prefix[-1]:
            raise FmuError(f"{self.path}: an FMI {self.description.fmiVersion} FMU: open it with "
                           "orchestrator.fmi.slave3.open_slave")  # fmt: skip
        self._fmu = self._open()

    def _open(self):
        return FMU2Slave(
            guid=self.description.guid,
            unzipDirectory=str(self.folder),
            modelIdentifier=self.description.coSimulation.modelIdentifier,
            instanceName=self.name,
        )

    # -- lifecycle -------------------------------------------------------------------------

    def _log(self, env, instance, status, category, message):
        text = message.decode("utf-8", "replace") if message else ""
        self.messages.append((status, text))

    def instantiate(self) -> None:
        callbacks = fmi2CallbackFunctions()
        self._logger = fmi2CallbackLoggerTYPE(self._log)  # keep the ctypes callback alive
        callbacks.logger = self._logger
        callbacks.allocateMemory = _fmpy_callbacks.allocateMemory
        callbacks.freeMemory = _fmpy_callbacks.freeMemory
        self._callbacks = callbacks
        self._instantiate(
            "fmi2Instantiate",
            lambda: self._fmu.instantiate(callbacks=callbacks, loggingOn=self._logging),
        )

    def _instantiate(self, function: str, instantiate) -> None:
        try:
            # quadtrack's own FMUs: report failures through the log only (we read it), not
            # also on stderr with fmi2Fatal as for other hosts (fmus/fmi_adapter.py)
            os.environ[MASTER_ENVIRONMENT] = "1"
            try:
                instantiate()
            finally:
                os.environ.pop(MASTER_ENVIRONMENT, None)
        except Exception:
            raise SlaveError(self.name, function, None, self._errors(), self.now) from None
        self.instantiated = True

    def _call(self, function: str, call, *args):
        if self.dead:
            raise SlaveError(
                self.name, function, fmi2Fatal, "not called after a fatal status", self.now
            )
        try:
            return call(*args)
        except FMICallException as error:
            if error.status == fmi2Fatal:
                self.dead = True
            raise SlaveError(self.name, function, error.status, self._errors(), self.now) from None
        except OSError as error:  # ctypes access violation and the like
            self.dead = True
            raise SlaveError(self.name, function, fmi2Fatal, one_line(error), self.now) from None

    def _errors(self) -> str:
        """The last error messages the FMU logged (or its warnings, if no error)."""
        errors = [m for s, m in self.messages if s >= fmi2Error]
        chosen = errors[-3:] or [m for s, m in self.messages if s >= fmi2Warning][-3:]
        return one_line("; ".join(chosen))

    def setup(self, start_time: float, stop_time: float | None = None) -> None:
        self._call(
            "fmi2SetupExperiment",
            lambda: self._fmu.setupExperiment(startTime=start_time, stopTime=stop_time),
        )

    def enter_initialization(self) -> None:
        self._call("fmi2EnterInitializationMode", self._fmu.enterInitializationMode)

    def exit_initialization(self) -> None:
        before = len(self.messages)
        self._call(f"{self.prefix}ExitInitializationMode", self._fmu.exitInitializationMode)
        # pythonfmu cannot return an error from exitInitializationMode: an FMU that logged an
        # error while initializing has failed to initialize.
        failed = [m for s, m in self.messages[before:] if s >= fmi2Error]
        if failed:
            raise SlaveError(
                self.name,
                f"{self.prefix}ExitInitializationMode",
                fmi2Error,
                one_line("; ".join(failed)),
                self.now,
            )

    def do_step(self, time: float, step: float) -> None:
        self._call("fmi2DoStep", self._fmu.doStep, time, step)

    def terminate(self) -> None:
        if self.instantiated and not self.dead:
            self._call(f"{self.prefix}Terminate", self._fmu.terminate)

    def free(self) -> None:
        """Free the instance but keep the library loaded (see the module docstring)."""
        if self.instantiated and not self.dead:
            self._fmu.fmi2FreeInstance(self._fmu.component)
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
            self._call(batch.function, lambda b=batch: self._status(b.function, b.call()))

    def get_values(self, names) -> dict:
        """Read variables by name, one batched call per type."""
        out = {}
        for kind, chosen in _by_type(self.variables, names).items():
            batch = self.batch(kind, [self.vr(n) for n in chosen], setter=False)
            self._call(batch.function, lambda b=batch: self._status(b.function, b.call()))
            out.update((n, from_c(v, kind)) for n, v in zip(chosen, batch.values))
        return out

    def _status(self, function: str, status: int) -> None:
        check(self, function, status, self.now)

    # -- the master's hot path ---------------------------------------------------------------

    def batch(self, kind: str, refs: list[int], setter: bool) -> Batch:
        """A preallocated batched get or set of ``refs`` (after :meth:`instantiate`)."""
        return Batch(self, kind, refs, setter)

    def stepper(self):
        """``step(t, h) -> status``: the raw ``fmi2DoStep`` (after :meth:`instantiate`)."""
        raw = self._fmu._functions["fmi2DoStep"]
        component = self._fmu.component
        return lambda t, h: raw(component, t, h, 1)


def _by_type(variables: dict, names) -> dict[str, list[str]]:
    """``names`` grouped by the FMI type of their variable (types in table order)."""
    groups: dict[str, list[str]] = {kind: [] for kind in NAMES}
    for name in names:
        groups[variables[name].type].append(name)
    return {kind: chosen for kind, chosen in groups.items() if chosen}


class Batch:
    """One batched ``fmi2Get<Type>``/``fmi2Set<Type>`` on one slave, arrays preallocated
    (``fmi3Get<Type>``/``fmi3Set<Type>`` for an FMI 3.0 one: one more argument, the number of
    values, equal to the number of scalar variables).

    ``values`` is a ctypes array (index it, or view it with ``numpy.ctypeslib.as_array``);
    ``call()`` returns the raw FMI status (0 ok, 1 warning, 2 discard, 3 error, 4 fatal) and
    is the hot-path call of the master: no list is built and no wrapper runs. Build it after
    :meth:`Slave.instantiate`. Check a non-zero status with :meth:`Slave.check`.
    """

    __slots__ = ("kind", "function", "n", "refs", "vr", "values", "_raw", "_component", "call")

    def __init__(self, slave: Slave, kind: str, refs: list[int], setter: bool):
        ctype, suffix = call(slave.description.fmiVersion, kind)
        self.kind = kind
        self.function = f"{slave.prefix}{'Set' if setter else 'Get'}{suffix}"
        self.n = len(refs)
        self.refs = list(refs)
        self.vr = (fmi2ValueReference * self.n)(*refs)
        self.values = (ctype * self.n)()
        self._raw = raw = slave._fmu._functions[self.function]
        self._component = component = slave._fmu.component
        # the count as a C size_t once (ctypes converts a Python int on every call)
        vr, n, values = self.vr, c_size_t(self.n), self.values
        if slave.prefix == "fmi3":
            self.call = lambda: raw(component, vr, n, values, n)
        else:
            self.call = lambda: raw(component, vr, n, values)


def check(slave: Slave, function: str, status: int, time: float | None = None) -> None:
    """Raise :class:`SlaveError` for a status worse than warning (fatal marks it dead)."""
    if status > fmi2Warning:
        if status == fmi2Fatal:
            slave.dead = True
        raise SlaveError(slave.name, function, status, slave._errors(), time)
