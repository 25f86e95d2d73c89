"""One FMI 3.0 co-simulation instance: :class:`orchestrator.fmi.slave.Slave` over fmpy's
``FMU3Slave``.

What differs from FMI 2.0, and nothing else (the batches, the error handling and the
interface are the slave's):

* ``fmi3InstantiateCoSimulation`` with a log callback of FMI 3.0's signature (no event mode,
  no early return, no intermediate update);
* no ``fmi2SetupExperiment``: the start and stop times go to
  ``fmi3EnterInitializationMode``;
* ``fmi3DoStep`` has four output arguments (event handling needed, terminate, early return,
  last successful time), allocated once for the raw stepper; a request to terminate is
  recorded in :attr:`Slave3.terminate_requested` (the master's run ends at its stop time);
* batched gets and sets pass the number of values (that of the scalar variables: arrays are
  not connected by this master);
* ``fmi3FreeInstance`` frees the instance and leaves the library loaded, as for FMI 2.0.
"""

from __future__ import annotations

from pathlib import Path

from fmpy.fmi3 import FMU3Slave, fmi3Boolean, fmi3Float64

from .archive import unpacked
from .slave import Slave


def open_slave(name: str, fmu: str | Path, logging: bool = True) -> Slave:
    """A :class:`Slave` of the FMI 2.0 FMU ``fmu``, or a :class:`Slave3` of an FMI 3.0 one."""
    version = unpacked(Path(fmu))[1].fmiVersion
    return (Slave3 if version.startswith("3") else Slave)(name, fmu, logging)


class Slave3(Slave):
    """One instance of an FMI 3.0 co-simulation FMU, named ``name`` in its system."""

    prefix = "fmi3"

    def _open(self):
        self._start = 0.0
        self._stop: float | None = None
        self.terminate_requested = False
        return FMU3Slave(
            guid=self.description.guid,
            unzipDirectory=str(self.folder),
            modelIdentifier=self.description.coSimulation.modelIdentifier,
            instanceName=self.name,
        )

    def _log3(self, environment, status, category, message):
        text = message.decode("utf-8", "replace") if message else ""
        self.messages.append((status, text))

    def instantiate(self) -> None:
        # fmpy wraps the callback in a fmi3LogMessageCallback and keeps it alive
        self._instantiate(
            "fmi3InstantiateCoSimulation",
            lambda: self._fmu.instantiate(loggingOn=self._logging, logMessage=self._log3),
        )

    def setup(self, start_time: float, stop_time: float | None = None) -> None:
        """FMI 3.0 has no setup call: the times are passed on entering initialization."""
        self._start, self._stop = start_time, stop_time

    def enter_initialization(self) -> None:
        self._call(
            "fmi3EnterInitializationMode",
            lambda: self._fmu.enterInitializationMode(startTime=self._start, stopTime=self._stop),
        )

    def do_step(self, time: float, step: float) -> None:
        step_once = self.stepper()
        self._call("fmi3DoStep", lambda: self._status("fmi3DoStep", step_once(time, step)))

    def free(self) -> None:
        """Free the instance but keep the library loaded (see orchestrator.fmi.slave)."""
        if self.instantiated and not self.dead:
            self._fmu.fmi3FreeInstance(self._fmu.component)
        self.instantiated = False

    def stepper(self):
        """``step(t, h) -> status``: the raw ``fmi3DoStep`` (after :meth:`instantiate`)."""
        raw = self._fmu._functions["fmi3DoStep"]
        component = self._fmu.component
        event, terminate, early = fmi3Boolean(), fmi3Boolean(), fmi3Boolean()
        last = fmi3Float64()

        def step(t: float, h: float) -> int:
            # the out-params passed as they are (ctypes passes them by reference: about 0.6
            # us per call faster than byref() objects, and than unpacking a tuple of them)
            status = raw(component, t, h, True, event, terminate, early, last)
            if terminate.value:
                self.terminate_requested = True
            return status

        return step
