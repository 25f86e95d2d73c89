"""The contract between a pure model and its FMI adapter.

A model is a plain Python class whose FMI variables are plain attributes. Its interface is one
table, ``VARIABLES``: a tuple of :class:`Var`, each naming an attribute with its causality,
type, start value, unit and description. The table is the only place a variable is declared:
the FMI adapter (``fmus.fmi.fmi2``) registers it, the build writes it into
``modelDescription.xml``, and the in-process runner reads it. Parameters that pure code
(``estimators``) also takes come from a parameter table (a frozen dataclass, see
``estimators.parameters``) through :func:`parameter_vars`, so that each is still declared once.

A model implements two methods:

``initialize()``
    called once after the parameters and start values are set (FMI: exit initialization mode).
    It checks its parameters (raising :class:`ModelError` naming the bad one) and computes its
    initial outputs.
``step(t, dt)``
    advances from ``t`` to ``t + dt`` with the inputs held, and updates the outputs. A
    numerical failure raises :class:`ModelError`. The caller (the FMI adapter, the in-process
    runner) has checked that every Real input is finite (:meth:`Model.check_inputs_finite`);
    a model that can use non-finite inputs overrides that method.

This module imports neither pythonfmu nor fmpy: models run in-process without FMI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from operator import itemgetter

INPUT = "input"
OUTPUT = "output"
PARAMETER = "parameter"

_TYPES = (float, int, bool)


class ModelError(Exception):
    """A model refuses a parameter or input, or its numerics failed.

    ``variable`` names the FMI variable at fault when there is one.
    """

    def __init__(self, message: str, variable: str | None = None):
        super().__init__(message)
        self.variable = variable


@dataclass(frozen=True)
class Var:
    """One FMI variable of a model: an attribute of the same name on the model instance.

    ``type`` is ``float`` (FMI Real), ``int`` (Integer) or ``bool`` (Boolean). ``tunable``
    parameters may be changed between steps (a scheduled event); other parameters are fixed
    after initialization. ``low`` and ``high`` (None: unbounded) are the variable's ``min`` and
    ``max`` in the model description, which a master checks before it sets a value
    (quadtrack's does at load) and the FMU checks at initialization; every parameter that sizes
    work or memory has one.
    """

    name: str
    causality: str
    start: float | int | bool
    description: str
    unit: str = ""
    type: type = float
    tunable: bool = False
    low: float | int | None = None
    high: float | int | None = None

    def __post_init__(self):
        if self.causality not in (INPUT, OUTPUT, PARAMETER):
            raise ValueError(
                f"{self.name}: causality {self.causality!r} is not one of "
                f"{INPUT}, {OUTPUT}, {PARAMETER}"
            )
        if self.type not in _TYPES:
            raise ValueError(f"{self.name}: type must be float, int or bool")
        if not self.description:
            raise ValueError(f"{self.name}: every variable needs a description")
        if self.type is bool and (self.low, self.high) != (None, None):
            raise ValueError(f"{self.name}: a Boolean has no min or max")

    @property
    def bounds_text(self) -> str:
        """The bounds in words ("0 to 64", ">= 0", "<= 5"; "" when unbounded)."""
        if self.low is not None and self.high is not None:
            return f"{self.low:g} to {self.high:g}"
        if self.low is not None:
            return f">= {self.low:g}"
        return f"<= {self.high:g}" if self.high is not None else ""

    def out_of_bounds(self, value) -> bool:
        """Whether ``value`` is outside [low, high] (NaN is: it is in no interval)."""
        if self.low is None and self.high is None:
            return False
        if value != value:  # NaN
            return True
        return (self.low is not None and value < self.low) or (
            self.high is not None and value > self.high
        )


def inputs(description: str, names: str, unit: str = "", start=0.0, type=float):
    """Several variables of one kind at once: ``inputs("rotor speed", "w1 w2 w3 w4", "rad/s")``."""
    return tuple(
        Var(n, INPUT, type(start), f"{description} ({n})", unit, type) for n in names.split()
    )


def outputs(description: str, names: str, unit: str = "", start=0.0, type=float):
    """Several output variables at once (see :func:`inputs`)."""
    return tuple(
        Var(n, OUTPUT, type(start), f"{description} ({n})", unit, type) for n in names.split()
    )


def parameter_vars(table: type, tunable: bool = False) -> tuple[Var, ...]:
    """The FMI parameters of a parameter table (a dataclass of :func:`estimators.parameters.
    parameter` fields), in field order: name, default, description, unit and bounds from the
    field, the FMI type from the default's type."""
    return tuple(
        Var(
            f.name,
            PARAMETER,
            f.default,
            f.metadata["description"],
            f.metadata["unit"],
            type(f.default),
            tunable,
            f.metadata.get("low"),
            f.metadata.get("high"),
        )
        for f in fields(table)
    )


def table_values(table: type, model: Model):
    """An instance of the parameter table ``table`` from the model's parameters of its names."""
    return table(**{f.name: getattr(model, f.name) for f in fields(table)})


class Model:
    """Base class of the pure models: sets every variable of ``VARIABLES`` to its start value."""

    #: One-line description (the FMI model name is the class's key in ``fmus.MODELS``).
    description: str = ""
    VARIABLES: tuple[Var, ...] = ()

    def __init__(self, **values):
        for var in self.VARIABLES:
            setattr(self, var.name, var.start)
        for name, value in values.items():
            self.set(name, value)

    @classmethod
    def variable(cls, name: str) -> Var:
        for var in cls.VARIABLES:
            if var.name == name:
                return var
        raise KeyError(f"{cls.__name__} has no variable {name!r}")

    def set(self, name: str, value) -> None:
        var = self.variable(name)
        setattr(self, name, var.type(value))

    def check_bounds(self) -> None:
        """Raise :class:`ModelError` naming the first variable outside its ``low`` and
        ``high`` (called before :meth:`initialize`: a host may not check the model
        description's min and max)."""
        for var in self.VARIABLES:
            value = getattr(self, var.name)
            if var.out_of_bounds(value):
                raise ModelError(f"parameter {var.name} = {value}: expected {var.bounds_text}"
                                 f"{' ' + var.unit if var.unit else ''}", var.name)  # fmt: skip

    def check_inputs_finite(self) -> None:
        """Raise :class:`ModelError` naming the first Real input that is NaN or infinite."""
        pick = type(self).__dict__.get("_real_input_pick")  # this class's own, not a parent's
        if pick is None:
            pick = type(self)._real_input_getter()
        total = sum(pick(self.__dict__))  # the inputs' values in one C call (itemgetter)
        if total - total == 0.0:  # fast path: a NaN or an infinity makes this NaN
            return
        for name in self._real_inputs():
            value = getattr(self, name)
            if not math.isfinite(value):
                raise ModelError(f"input {name} is {value}, expected a finite number", name)

    @classmethod
    def _real_inputs(cls) -> tuple[str, ...]:
        cached = cls.__dict__.get("_real_input_names")
        if cached is None:
            cached = tuple(
                v.name for v in cls.VARIABLES if v.causality == INPUT and v.type is float
            )
            cls._real_input_names = cached
        return cached

    @classmethod
    def _real_input_getter(cls):
        """``pick(attributes) -> tuple``: the Real inputs' values (cached on the class)."""
        names = cls._real_inputs()
        if len(names) > 1:
            pick = itemgetter(*names)
        else:  # itemgetter of one name returns the value, not a tuple
            pick = lambda attributes: tuple(attributes[n] for n in names)  # noqa: E731
        cls._real_input_pick = pick
        return pick

    @classmethod
    def implementation(cls) -> str:
        """How the model's compiled kernels run ("kernels: plant compiled (mypyc)"), or ""
        for a model without kernels: logged at initialization, recorded in run.json."""
        if not getattr(cls, "KERNELS", ()):
            return ""
        from .kernels import describe

        return describe(cls)

    def initialize(self) -> None:  # pragma: no cover - every model overrides it
        raise NotImplementedError

    def step(self, t: float, dt: float) -> None:  # pragma: no cover
        raise NotImplementedError


def require(condition: bool, variable: str, expected: str, value) -> None:
    """Parameter check: raise ``ModelError("parameter m = -1: expected > 0")`` when false."""
    if not condition:
        raise ModelError(f"parameter {variable} = {value}: expected {expected}", variable)


def require_positive(model: Model, *names: str) -> None:
    for name in names:
        value = getattr(model, name)
        require(value > 0 and math.isfinite(value), name, "a finite number > 0", value)


def require_non_negative(model: Model, *names: str) -> None:
    for name in names:
        value = getattr(model, name)
        require(value >= 0 and math.isfinite(value), name, "a finite number >= 0", value)
