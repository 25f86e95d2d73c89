"""An in-process slave: a plain Python model object driven without FMI.

The second kind of slave beside :class:`orchestrator.fmi.slave.Slave`, with the same interface
(lifecycle, ``batch``, ``stepper``, ``set_values``/``get_values``), so that one execution runs
both. The model is any object whose FMI variables are attributes of the same names and that
has ``initialize()`` (called at exit of initialization mode) and ``step(t, dt)``; an optional
``check_inputs_finite()`` is called before every step. The variables and their types come from
the component's model description, so a model slave is a drop-in for the FMU it mirrors.

What crosses the boundary is what would cross FMI: batches hold ctypes arrays of the FMI types
(C doubles, 32-bit ints), and a set converts with ``float``/``int``/``bool`` as the project's
FMI adapter does. An exception in the model becomes the FMI outcome the adapter gives it: a
failed step is a discard with the message logged at error, a failed initialization an error
of the exit of initialization mode, and every later step is refused; the errors follow the
slaves' one failure protocol (:mod:`orchestrator.fmi.protocol`) and name the functions of the
description's FMI version. With the same model code, an in-process run therefore equals the
FMI run to the last bit.

``model_errors``: the exception types by which the model reports a failure it describes
itself (a bad parameter, a NaN input): their message is logged alone; any other exception is
logged with its type, as an unexpected one.
"""

from __future__ import annotations

import traceback
from ctypes import c_double
from operator import itemgetter

from ..errors import one_line
from .protocol import DISCARD, ERROR, OK, Instance
from .types import TYPES, call
from .versions import fmi_version


class ModelBatch:
    """A batched get or set of model attributes (the :class:`orchestrator.fmi.slave.Batch`
    interface: ``function``, ``n``, ``refs``, ``values`` and ``call() -> status``).

    ``attributes``: ``(the model's attribute dictionary, the names of the values, whether a
    set converts with bool)``, what the compiled loop (:mod:`orchestrator.engine.native`)
    reads and writes itself, with the conversions of :meth:`_get` and :meth:`_set`."""

    __slots__ = (
        "kind", "function", "n", "refs", "values", "call", "attributes", "_names",
        "_attributes", "_convert", "_pick", "_view",
    )  # fmt: skip

    def __init__(self, slave: ModelSlave, kind: str, refs: list[int], setter: bool):
        ctype, suffix = call(slave.description.fmiVersion, kind)
        self.kind = kind
        self.function = slave.fmi.accessor(setter, suffix)
        self.n = len(refs)
        self.refs = list(refs)
        self.values = (ctype * self.n)()
        self._names = [slave.names[kind][r] for r in refs]
        self._attributes = slave.model.__dict__
        self._convert = TYPES[kind].python
        # the attributes' values as a tuple, in one call
        names = self._names
        if len(names) > 1:
            self._pick = itemgetter(*names)
        else:  # itemgetter of one name returns the value, not a tuple
            self._pick = lambda d, names=names: tuple(d[n] for n in names)
        # doubles read out of the array as Python floats (what float() of each gives), fast
        real = ctype is c_double and self.n > 0
        self._view = memoryview(self.values).cast("B").cast("d") if real else None
        self.call = self._set if setter else self._get
        self.attributes = (self._attributes, tuple(names), self._convert is bool)

    def _get(self) -> int:
        if self._convert is float:  # a C double takes any Python or numpy number as it is
            self.values[:] = self._pick(self._attributes)
        else:  # a C int takes only an int (a numpy bool or integer is converted first)
            self.values[:] = [int(v) for v in self._pick(self._attributes)]
        return OK

    def _set(self) -> int:
        if self._view is not None:
            self._attributes.update(zip(self._names, self._view))
        else:
            self._attributes.update(zip(self._names, map(self._convert, self.values)))
        return OK


class ModelSlave(Instance):
    """Component ``name`` run as the Python object ``model`` (see the module docstring)."""

    def __init__(self, name: str, model, description,
                 model_errors: tuple[type[BaseException], ...] = ()):  # fmt: skip
        super().__init__(name, fmi_version(description.fmiVersion))
        self.model = model
        self.description = description
        self.model_errors = tuple(model_errors)
        self.variables = {v.name: v for v in description.modelVariables}
        self.names = {kind: {} for kind in TYPES}  # type -> value reference -> attribute
        for v in description.modelVariables:
            if v.type in self.names:
                self.names[v.type][v.valueReference] = v.name
        self.failed = False  # the model raised: every later step is refused
        self._check_inputs = getattr(model, "check_inputs_finite", None)
        self._model_step = model.step

    # -- lifecycle ---------------------------------------------------------------------------

    def instantiate(self) -> None:
        self.instantiated = True

    def setup(self, start_time: float, stop_time: float | None = None) -> None:
        pass

    def enter_initialization(self) -> None:
        pass

    def exit_initialization(self) -> None:
        describe = getattr(self.model, "implementation", None)  # optional: how it runs
        text = describe() if callable(describe) else ""
        if text:
            self.messages.append((OK, f"{self.description.modelName}: {text}"))
        try:
            self.model.initialize()
        except Exception as error:
            self._fail("initialization failed", error)
            raise self.failure(self.fmi.exit_initialization, ERROR, self.now) from None

    def do_step(self, time: float, step: float) -> None:
        self.check(self.fmi.do_step, self._step(time, step), time)

    def terminate(self) -> None:
        pass

    def free(self) -> None:
        self.instantiated = False

    def _fail(self, where: str, error: BaseException) -> None:
        self.failed = True
        if isinstance(error, self.model_errors):  # described by the model: the message alone
            detail = str(error)
        else:
            detail = traceback.format_exception_only(type(error), error)[-1].strip()
        self.messages.append((ERROR, one_line(f"{self.description.modelName} {where}: {detail}")))

    def _step(self, t: float, h: float) -> int:
        if self.failed:
            self.messages.append((ERROR, f"{self.description.modelName}: not stepping after "
                                  "an earlier failure"))  # fmt: skip
            return DISCARD
        try:
            check = self._check_inputs
            if check is not None:
                check()
            self._model_step(t, h)
            return OK
        except Exception as error:
            return self.step_error(t, error)

    def step_error(self, t: float, error: Exception) -> int:
        """A step at ``t`` that raised ``error``: reported, and every later step refused."""
        self._fail(f"step at t={t:.6g} s failed", error)
        return DISCARD

    def model_calls(self) -> tuple:
        """``(check_inputs or None, step)``: what :meth:`_step` calls while the model has not
        failed, for a compiled loop that calls them itself (then :meth:`step_error` on an
        exception, :meth:`_step` once :attr:`failed`)."""
        return self._check_inputs, self._model_step

    # -- values ------------------------------------------------------------------------------

    def set_values(self, values: dict) -> None:
        for name, value in values.items():
            setattr(self.model, name, TYPES[self.variables[name].type].python(value))

    def get_values(self, names) -> dict:
        return {name: getattr(self.model, name) for name in names}

    # -- the master's hot path ---------------------------------------------------------------

    def batch(self, kind: str, refs: list[int], setter: bool) -> ModelBatch:
        return ModelBatch(self, kind, refs, setter)

    def stepper(self):
        return self._step
