"""What the FMI 2.0 and FMI 3.0 adapters share: a pure model bound to FMI value references.

:class:`ModelBinding` is a mixin of the two pythonfmu slave classes
(``fmus.fmi.fmi2.FmuAdapter`` on pythonfmu, ``fmus.fmi.fmi3.Fmu3Adapter`` on
pythonfmu3). It imports neither: each adapter names its library's pieces as class attributes,
``STATUS`` (whose ``ok``/``warning``/``error`` members both libraries' ``log`` takes),
``CAUSALITY``, ``VARIABILITY``, ``INITIAL`` (the enumerations, whose members have the same
names in both) and ``VARIABLE_CLASSES`` (model type -> the library's variable class). What it
gives both:

* the registration of every variable of the model's table (:meth:`_register`): causality,
  variability (``fixed``/``tunable`` parameters, ``continuous`` reals, ``discrete`` integers
  and Booleans), ``initial="calculated"`` on outputs, a unit on every real;

* the model instance, and per type (``float``/``int``/``bool``) value reference -> attribute
  name, with what may be set before and after initialization (FMI: never an output, a fixed
  parameter only until the end of initialization mode);
* the fast get/set (:meth:`ModelBinding._access`: the functions of :mod:`fmus.kernels.access`
  bound to the model, compiled with mypyc where a C compiler is, which the adapters install
  as the instance's ``get_real``/``set_real``... so that pythonfmu's call by name runs no
  Python frame; no pythonfmu wrapper per value) and the refusal of a forbidden write
  (:class:`ForbiddenWrite`, which the library turns into a fatal status);
* the failure report (:meth:`_fail`: the message logged with status error, one line), the
  model's initialization and step with every exception kept inside, and the exit guard.
"""

from __future__ import annotations

import traceback
from functools import partial

from ..kernels import access
from ..model import INPUT, OUTPUT, PARAMETER, Model, ModelError, Var
from .description import described, unit_of
from .exit_guard import guard_library_exit

#: Set (to any value) while an FMU is instantiated by quadtrack's master: the one place of
#: the name (``quadtrack.project`` passes it to the generic master; docs/fmus.md).
MASTER_ENVIRONMENT = "QUADTRACK_MASTER"
KINDS = (float, int, bool)
#: per type: the batched get and set of :mod:`fmus.kernels.access`
ACCESS = {
    float: (access.get_floats, access.set_floats),
    int: (access.get_ints, access.set_ints),
    bool: (access.get_bools, access.set_bools),
}


class ForbiddenWrite(Exception):
    """A write FMI forbids (an output; a fixed parameter after initialization)."""


class ModelBinding:
    """The model side of an adapter (see the module docstring)."""

    model_class: type[Model] = Model
    # the library's enumerations (Fmi2Status or Fmi3Status, ...) and variable classes
    STATUS = CAUSALITY = VARIABILITY = INITIAL = None
    VARIABLE_CLASSES: dict = {}

    def _bind_model(self) -> None:
        """Create the model and register every variable of its table, in table order."""
        self.description = self.model_class.description
        self.model = self.model_class()
        self.failed = False
        self._references: dict[str, int] = {}  # variable name -> value reference
        self._names: dict[type, dict[int, str]] = {kind: {} for kind in KINDS}
        self._settable_before: dict[type, dict[int, str]] = {kind: {} for kind in KINDS}
        self._settable_after: dict[type, dict[int, str]] = {kind: {} for kind in KINDS}
        for var in self.model_class.VARIABLES:
            vr = self._register(var)
            self._names[var.type][vr] = var.name
            if var.causality != OUTPUT:
                self._settable_before[var.type][vr] = var.name
                if var.causality == INPUT or var.tunable:
                    self._settable_after[var.type][vr] = var.name
        self._settable = self._settable_before

    def _register(self, var: Var) -> int:
        """Register ``var`` with the library; returns the value reference it gave it."""
        kind = var.type
        if var.causality == PARAMETER:
            variability = self.VARIABILITY.tunable if var.tunable else self.VARIABILITY.fixed
        else:
            continuous = kind is float
            variability = self.VARIABILITY.continuous if continuous else self.VARIABILITY.discrete
        extra = {"unit": unit_of(var)} if kind is float else {}
        registered = self.VARIABLE_CLASSES[kind](
            var.name,
            **extra,
            causality=getattr(self.CAUSALITY, var.causality),  # "input" -> CAUSALITY.input
            variability=variability,
            initial=self.INITIAL.calculated if var.causality == OUTPUT else None,
            description=described(var),
            getter=self._getter(var),
            setter=self._setter(var),
        )
        self.register_variable(registered)
        self._references[var.name] = registered.value_reference
        return registered.value_reference

    def _getter(self, var: Var):
        model, name = self.model, var.name
        return lambda: getattr(model, name)

    def _setter(self, var: Var):
        model, name, kind = self.model, var.name, var.type
        return lambda value: setattr(model, name, kind(value))

    # -- get/set: the hot path -------------------------------------------------------------

    def _access(self, kind):
        """``(get(vrs) -> list, set(vrs, values))`` of the model's variables of type
        ``kind`` (a set takes what may be set now: call again once initialization ends)."""
        get, put = ACCESS[kind]
        values = self.model.__dict__
        return (partial(get, values, self._names[kind]),
                partial(put, values, self._settable[kind], partial(self._refuse, kind)))

    def _bind_access(self) -> None:
        """Install the adapter's get and set functions (:meth:`_access`) on the instance."""
        raise NotImplementedError

    def _refuse(self, kind, vr) -> None:
        """Report a write FMI forbids and fail the call (the library returns fatal)."""
        name = self._names[kind].get(vr)
        if name is None:
            what = f"value reference {vr} is not a {kind.__name__} variable"
        elif self.model_class.variable(name).causality == OUTPUT:
            what = f"{name} is an output: it cannot be set"
        else:
            what = f"{name} is a fixed parameter: it cannot be set after initialization"
        self._report(f"{self.modelName}: refused write: {what}")
        raise ForbiddenWrite(what)

    # -- failures ----------------------------------------------------------------------------

    def _report(self, message: str) -> None:
        """Log ``message`` with status error (an adapter may also show it elsewhere)."""
        self.log(message, self.STATUS.error)

    def _failure(self, where: str, error: BaseException) -> str:
        """Mark the instance failed, report ``error`` and return the message."""
        self.failed = True
        if isinstance(error, ModelError):
            message = f"{self.modelName} {where}: {error}"
        else:
            detail = traceback.format_exception_only(type(error), error)[-1].strip()
            message = f"{self.modelName} {where}: {detail}"
        self._report(message)
        return message

    def _initialize_model(self) -> None:
        """Leave initialization mode: fixed parameters are frozen, the model initialized
        (a failure is reported, never raised), the exit guard registered."""
        self._settable = self._settable_after
        self._bind_access()  # the sets now refuse the fixed parameters
        implementation = self.model_class.implementation()
        if implementation:
            self.log(f"{self.modelName}: {implementation}", self.STATUS.ok)
        how = "compiled (mypyc)" if access.COMPILED else "Python"
        self.log(f"{self.modelName}: FMI access {how}", self.STATUS.ok)
        try:
            self.model.check_bounds()
            self.model.initialize()
        except Exception as error:  # never let it escape (the library: fatal)
            self._fail("initialization failed", error)
        finally:
            self._guard_exit()

    def _fail(self, where: str, error: BaseException) -> None:
        self._failure(where, error)

    def _step_model(self, current_time: float, step_size: float) -> bool:
        """One step of the model; False after a failure (reported with :meth:`_fail`)."""
        try:
            self.model.check_inputs_finite()
            self.model.step(current_time, step_size)
            return True
        except Exception as error:
            self._fail(f"step at t={current_time:.6g} s failed", error)
            return False

    def _guard_exit(self) -> None:
        try:
            guard_library_exit(self.resources)
        except Exception as error:  # a failed guard must not fail the FMU
            self.log(f"{self.modelName}: exit guard not registered: {error}", self.STATUS.warning)
