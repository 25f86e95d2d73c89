"""The FMI 3.0 adapter: one pythonfmu3 slave class serves every pure model.

The twin of ``fmus.fmi.fmi2`` (FMI 2.0, pythonfmu), from the same ``VARIABLES`` table and
the same model code, sharing :mod:`fmus.fmi.binding`. A generated FMU script
(``fmus.fmi.build`` with ``fmi=3``) declares ``class Quadrotor(Fmi3Adapter): model_class =
QuadrotorModel``; pythonfmu3 takes ``modelName`` and ``modelIdentifier`` from the class name.

Types: ``float`` -> Float64, ``int`` -> Int32 (FMI 2.0's Integer: 32 bits), ``bool`` ->
Boolean. pythonfmu3's other classes are avoided: Binary, Clock, Float32 and the small
integers have no Python class in pythonfmu3 0.3.4 and abort the process when called.

What it writes into ``modelDescription.xml`` beyond pythonfmu3's defaults, as the FMI 2.0
build does, so that ``fmpy validate`` finds no problem:

* ``description``, ``author``, ``license``, an ``instantiationToken`` derived from the
  sources' content hash (pythonfmu3 draws a fresh uuid1 on every build), a
  ``DefaultExperiment`` (start 0, step 1 ms);
* per variable: causality, description, variability (``fixed``/``tunable`` parameters,
  ``continuous`` Float64, ``discrete`` Int32 and Boolean), ``initial="calculated"`` on outputs,
  a ``unit`` on every Float64 and ``UnitDefinitions`` with the SI base units;
* the independent variable ``time`` (Float64, causality ``independent``: FMI 3.0 requires
  one; the master neither sets nor records it), registered last so that the model's
  variables keep the value references of their table positions;
* a ``ModelStructure`` whose ``Output`` elements depend on nothing during a step and whose
  ``InitialUnknown`` elements depend on the inputs and parameters.

Failures: FMI 3.0 lets Python return an error from a step (``Fmi3StepResult``), and pythonfmu3
forwards log messages without debug logging, so every host sees the message in its log and
a failed step (or a step after a failed initialization) returns ``fmi3Error``; no exception
escapes (it would be fatal and leave the instance half-freed). A forbidden write still raises
(pythonfmu3's set functions cannot return a status: fatal), as in FMI 2.0.
"""

from __future__ import annotations

import uuid
from xml.etree.ElementTree import Element

from pythonfmu3 import Boolean, DefaultExperiment, Float64, Fmi3Slave, Fmi3StepResult, Int32
from pythonfmu3.enums import Fmi3Causality, Fmi3Initial, Fmi3Status, Fmi3Variability

from ..model import OUTPUT, Var
from .binding import ModelBinding
from .description import add_bounds, model_structure, unit_definitions

__all__ = ["Fmu3Adapter"]

#: The name of the independent variable (FMI 3.0 requires one).
TIME = "time"
_TIME_UNIT = Var(TIME, OUTPUT, 0.0, "simulated time", "s")  # its unit, for UnitDefinitions
#: A step's results (immutable: made once, not on every step; pythonfmu3 reads their status
#: and terminateSimulation).
_STEP_OK = Fmi3StepResult()
_STEP_FAILED = Fmi3StepResult(status=Fmi3Status.error)


class Fmu3Adapter(ModelBinding, Fmi3Slave):
    """FMI 3.0 co-simulation slave around ``model_class`` (a :class:`fmus.model.Model`)."""

    STATUS = Fmi3Status  # the library's pieces that ModelBinding uses
    CAUSALITY = Fmi3Causality
    VARIABILITY = Fmi3Variability
    INITIAL = Fmi3Initial
    VARIABLE_CLASSES = {float: Float64, int: Int32, bool: Boolean}
    source_hash: str = ""
    author = "quadtrack"
    license = "MIT"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        # pythonfmu3's base __init__ set these on the instance: ours override them
        self.author, self.license = type(self).author, type(self).license
        self.default_experiment = DefaultExperiment(start_time=0.0, step_size=0.001)
        if self.source_hash:
            self.guid = uuid.uuid5(
                uuid.NAMESPACE_URL, f"quadtrack/fmi3/{self.modelName}/{self.source_hash}"
            )
        self.time = 0.0
        self._bind_model()
        self._time_vr = len(self.vars)
        self.register_variable(
            Float64(
                TIME,
                causality=Fmi3Causality.independent,
                variability=Fmi3Variability.continuous,
                description="simulated time",
                unit="s",
                getter=lambda: self.time,
            )  # fmt: skip
        )
        self._bind_access()
        self._guard_exit()

    def _bind_access(self) -> None:
        """pythonfmu3 calls these by name: the instance's own attributes, which shadow
        pythonfmu3's methods (:meth:`fmus.fmi.binding.ModelBinding._access`); the Float64
        get keeps a method for the independent variable."""
        self._get_float64, self.set_float64 = self._access(float)
        self.get_int32, self.set_int32 = self._access(int)
        self.get_boolean, self.set_boolean = self._access(bool)

    def get_float64(self, vrs):
        try:  # the hot path: the model's variables only (no search for the time's reference)
            return self._get_float64(vrs)
        except TypeError:  # a reference that is no model Float64: the time's, or a bad one
            if self._time_vr not in vrs:
                raise
        # the independent variable is the adapter's, not the model's
        return [self.time if vr == self._time_vr else self._get_float64([vr])[0]
                for vr in vrs]  # fmt: skip

    # -- modelDescription.xml ------------------------------------------------------------

    def to_xml(self, model_options=None) -> Element:
        root = super().to_xml(model_options or {})
        # the units of the model's variables and of the time (seconds)
        definitions = unit_definitions(self.model_class.VARIABLES + (_TIME_UNIT,))
        if definitions is not None:
            # FMI 3.0 orders UnitDefinitions right after the CoSimulation element.
            position = list(root).index(root.find("CoSimulation")) + 1
            root.insert(position, definitions)
        add_bounds(root, self.model_class.VARIABLES, fmi3=True)
        root.remove(root.find("ModelStructure"))
        root.append(model_structure(self.model_class.VARIABLES, self._references))
        return root

    # -- callbacks -------------------------------------------------------------------------

    def exit_initialization_mode(self):
        self._initialize_model()

    def terminate(self):
        self._guard_exit()

    def do_step(self, current_time: float, step_size: float) -> Fmi3StepResult:
        if self.failed:
            self.log(f"{self.modelName}: not stepping after an earlier failure", Fmi3Status.error)
            return _STEP_FAILED
        if not self._step_model(current_time, step_size):
            return _STEP_FAILED
        self.time = current_time + step_size
        return _STEP_OK
