"""What differs between an FMI 2.0 and an FMI 3.0 co-simulation slave, in one table.

One :class:`FmiVersion` per major version: the names of the functions a slave calls (every
error names the function of the FMU's own version: ``fmi3Terminate``, never
``fmi2Terminate``, for an FMI 3.0 FMU), fmpy's slave class, how the log callback is handed
to it at instantiation, which call takes the start and stop times, and the arguments of the
raw ``doStep`` and of a batched get or set (the master's hot path). Everything else, the
lifecycle, the batches and the failure protocol, is the same code for both
(:class:`orchestrator.fmi.slave.Slave`).

=====================  =============================  ==================================
                       FMI 2.0                        FMI 3.0
=====================  =============================  ==================================
instantiate            ``fmi2Instantiate`` with a     ``fmi3InstantiateCoSimulation``
                       callback structure             with a log message callback
start and stop times   ``fmi2SetupExperiment``        ``fmi3EnterInitializationMode``
doStep arguments       ``(c, t, h, noSetPrior)``      ``(c, t, h, noSetPrior, event,
                                                      terminate, earlyReturn, last)``
batched get/set        ``(c, vr, nvr, values)``       ``(c, vr, nvr, values, nValues)``
=====================  =============================  ==================================

The log callbacks of both versions end in ``(..., status, category, message)``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.fmi2 import defaultCallbacks as _fmi2_default_callbacks
from fmpy.fmi3 import FMU3Slave, fmi3Boolean, fmi3Float64


def _fmi2_instantiate_arguments(log) -> dict:
    """fmpy's ``FMU2Slave.instantiate`` keywords for the log callback ``log(*arguments)``
    (the structure keeps the ctypes callback alive while the caller holds it)."""
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(log)
    callbacks.allocateMemory = _fmi2_default_callbacks.allocateMemory
    callbacks.freeMemory = _fmi2_default_callbacks.freeMemory
    return {"callbacks": callbacks}


def _fmi3_instantiate_arguments(log) -> dict:
    """fmpy's ``FMU3Slave.instantiate`` keywords (it wraps ``log`` and keeps it alive)."""
    return {"logMessage": log}


def _fmi2_stepper(raw, component, slave) -> Callable[[float, float], int]:
    return lambda t, h: raw(component, t, h, 1)


def _fmi3_stepper(raw, component, slave) -> Callable[[float, float], int]:
    event, terminate, early = fmi3Boolean(), fmi3Boolean(), fmi3Boolean()
    last = fmi3Float64()

    def step(t: float, h: float) -> int:
        # the out-parameters passed as they are (ctypes passes them by reference: about 0.6
        # us per call faster than byref() objects, and than unpacking a tuple of them)
        status = raw(component, t, h, True, event, terminate, early, last)
        if terminate.value:
            slave.terminate_requested = True
        return status

    return step


def _fmi2_batch_call(raw, component, vr, n, values) -> Callable[[], int]:
    return lambda: raw(component, vr, n, values)


def _fmi3_batch_call(raw, component, vr, n, values) -> Callable[[], int]:
    # the number of values equals the number of scalar variables (arrays are not connected)
    return lambda: raw(component, vr, n, values, n)


@dataclass(frozen=True)
class FmiVersion:
    """One row of the table (see the module docstring)."""

    major: str  # "2" or "3"
    prefix: str  # of every function: "fmi2", "fmi3"
    instantiate: str
    setup: str | None  # the call that takes the start and stop times; None: initialization
    enter_initialization: str
    exit_initialization: str
    do_step: str
    terminate: str
    free: str
    fmu_class: type  # fmpy's slave class
    #: ``log -> keywords of fmu_class.instantiate`` that install ``log(*arguments)``
    instantiate_arguments: Callable[[Callable], dict]
    #: ``(raw doStep, instance, slave) -> step(t, h) -> status``
    stepper: Callable
    #: ``(raw get/set, instance, value references, size_t count, values) -> call() -> status``
    batch_call: Callable

    def accessor(self, setter: bool, suffix: str) -> str:
        """``fmi2SetReal``, ``fmi3GetFloat64``, ...: the batched call of type ``suffix``."""
        return f"{self.prefix}{'Set' if setter else 'Get'}{suffix}"

    @property
    def set_any(self) -> str:
        """What a set of values of several types is named as while it runs: ``fmi2Set*``."""
        return f"{self.prefix}Set*"


FMI2 = FmiVersion(
    major="2",
    prefix="fmi2",
    instantiate="fmi2Instantiate",
    setup="fmi2SetupExperiment",
    enter_initialization="fmi2EnterInitializationMode",
    exit_initialization="fmi2ExitInitializationMode",
    do_step="fmi2DoStep",
    terminate="fmi2Terminate",
    free="fmi2FreeInstance",
    fmu_class=FMU2Slave,
    instantiate_arguments=_fmi2_instantiate_arguments,
    stepper=_fmi2_stepper,
    batch_call=_fmi2_batch_call,
)
FMI3 = FmiVersion(
    major="3",
    prefix="fmi3",
    instantiate="fmi3InstantiateCoSimulation",
    setup=None,
    enter_initialization="fmi3EnterInitializationMode",
    exit_initialization="fmi3ExitInitializationMode",
    do_step="fmi3DoStep",
    terminate="fmi3Terminate",
    free="fmi3FreeInstance",
    fmu_class=FMU3Slave,
    instantiate_arguments=_fmi3_instantiate_arguments,
    stepper=_fmi3_stepper,
    batch_call=_fmi3_batch_call,
)
#: The rows by major version.
VERSIONS = {v.major: v for v in (FMI2, FMI3)}


def fmi_version(text: str) -> FmiVersion:
    """The row of a model description's ``fmiVersion`` ("2.0", "3.0"; KeyError otherwise:
    the config check refuses any other version before a slave is made)."""
    return VERSIONS[text.split(".")[0]]
