"""The thin FMI adapter: one pythonfmu slave class serves every pure model.

A generated FMU script (``fmus.fmi.build``) declares ``class Quadrotor(FmuAdapter): model_class =
QuadrotorModel``, the class named by the model's key in ``fmus.MODELS``: pythonfmu takes the
FMI ``modelName`` and ``modelIdentifier`` from that class name. This module registers the
model's ``VARIABLES`` table as pythonfmu variables (getters and setters on the model
instance) and keeps every exception of the model inside the callbacks.

A failure (a bad parameter at initialization, a step that fails, a write that FMI forbids)
is logged with status error and, because pythonfmu returns only OK, discard or fatal and
forwards log messages only when the host turned debug logging on, reported by host:

* in quadtrack's master (``quadtrack.project`` has the master set
  :data:`fmus.fmi.binding.MASTER_ENVIRONMENT` around ``fmi2Instantiate``; it always reads
  the log): a failed initialization refuses every later step, a failed step returns
  ``fmi2Discard``; the master names the message;
* in any other host (fmpy, libcosim, ecos, a C program): the message is also written to
  standard error, one line, and the callback returns ``fmi2Fatal``, so that the host stops
  and reports a failure instead of a normal end (docs/fmus.md lists what each shows).

What it writes into ``modelDescription.xml`` beyond pythonfmu's defaults, so that ``fmpy
validate`` finds no problem and the description says what the FMU does:

* ``description`` (the model class's), ``author="quadtrack"``, ``license="MIT"``, a
  ``guid`` derived from the sources' content hash (the same sources give the same GUID), and
  a ``DefaultExperiment`` (start 0, step 1 ms);
* per variable: ``causality`` and ``description`` from its :class:`~fmus.model.Var`;
  ``variability`` ``fixed`` or ``tunable`` for parameters, ``continuous`` for Real and
  ``discrete`` for Integer and Boolean inputs and outputs; ``initial="calculated"`` (no
  start) on outputs; a ``unit`` on every Real (``"1"`` when dimensionless);
* ``UnitDefinitions`` with the SI ``BaseUnit`` of each unit, and a ``ModelStructure`` whose
  outputs depend on nothing during a step and, initially, on the inputs and parameters
  (:mod:`fmus.fmi.description`).

The value references are those pythonfmu assigned when each variable was registered (read
back from the registered variable, not assumed); the fast ``get_*``/``set_*`` map them to
the model's attribute names. What this adapter shares with the FMI 3.0 one
(``fmus.fmi.fmi3``) is in :mod:`fmus.fmi.binding`.
"""

from __future__ import annotations

import os
import sys
import uuid
from xml.etree.ElementTree import Element

from pythonfmu import DefaultExperiment, Fmi2Slave
from pythonfmu.enums import Fmi2Causality, Fmi2Initial, Fmi2Status, Fmi2Variability
from pythonfmu.variables import Boolean, Integer, Real

from .binding import MASTER_ENVIRONMENT, ForbiddenWrite, ModelBinding
from .description import add_bounds, model_structure, unit_definitions

__all__ = ["FmuAdapter", "ForbiddenWrite", "MASTER_ENVIRONMENT"]


def _with_unit(fmi_class):
    """A pythonfmu variable class whose XML carries ``unit`` on its type element."""

    class WithUnit(fmi_class):
        def __init__(self, name, unit="", **kwargs):
            super().__init__(name, **kwargs)
            self.unit = unit

        def to_xml(self) -> Element:
            node = super().to_xml()
            if self.unit:
                node[0].set("unit", self.unit)
            return node

    return WithUnit


class FmuAdapter(ModelBinding, Fmi2Slave):
    """FMI 2.0 co-simulation slave around ``model_class`` (a :class:`fmus.model.Model`)."""

    STATUS = Fmi2Status  # the library's pieces that ModelBinding uses
    CAUSALITY = Fmi2Causality
    VARIABILITY = Fmi2Variability
    INITIAL = Fmi2Initial
    # FMI 2.0 allows a unit on Real variables only.
    VARIABLE_CLASSES = {float: _with_unit(Real), int: Integer, bool: Boolean}
    #: Content hash of the bundled sources, set by the build; the GUID derives from it so that
    #: the same sources always give the same modelDescription.
    source_hash: str = ""
    author = "quadtrack"
    license = "MIT"
    default_experiment = DefaultExperiment(start_time=0.0, step_size=0.001)
    #: The FMU script's module dictionary and the references held to it (see __init__).
    script_globals: dict | None = None
    script_globals_refs: list = []

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        if self.script_globals is not None:
            # pythonfmu 0.7.0's loader releases one reference to the script module's dict on
            # every fmi2Instantiate that it never took (findClass: Py_DECREF(PyModule_GetDict)).
            # Without this compensating reference the second instance of an FMU in a process
            # frees the dict and segfaults.
            self.script_globals_refs.append(self.script_globals)
        # pythonfmu set self.modelName to this class's name: the model's key in fmus.MODELS
        if self.source_hash:
            self.guid = uuid.uuid5(
                uuid.NAMESPACE_URL, f"quadtrack/{self.modelName}/{self.source_hash}"
            )
        self._fatal_sent = False
        # hosted by quadtrack's master (it reads the log): see the module docstring
        self.in_master = MASTER_ENVIRONMENT in os.environ
        self._bind_model()
        self._bind_access()
        self._guard_exit()

    def _bind_access(self) -> None:
        """pythonfmu calls these by name: the instance's own attributes, which shadow
        pythonfmu's methods (:meth:`fmus.fmi.binding.ModelBinding._access`)."""
        self.get_real, self.set_real = self._access(float)
        self.get_integer, self.set_integer = self._access(int)
        self.get_boolean, self.set_boolean = self._access(bool)

    # -- modelDescription.xml ------------------------------------------------------------

    def to_xml(self, model_options=None) -> Element:
        root = super().to_xml(model_options or {})
        definitions = unit_definitions(self.model_class.VARIABLES)
        if definitions is not None:
            # FMI 2.0 orders UnitDefinitions right after the CoSimulation element.
            position = list(root).index(root.find("CoSimulation")) + 1
            root.insert(position, definitions)
        # the model structure with its dependencies replaces pythonfmu's (which has none);
        # the variables are registered in table order, so the indices are the table's
        add_bounds(root, self.model_class.VARIABLES, fmi3=False)
        root.remove(root.find("ModelStructure"))
        root.append(model_structure(self.model_class.VARIABLES))
        return root

    # -- callbacks -------------------------------------------------------------------------

    def _report(self, message: str) -> None:
        """Log ``message`` at error; outside quadtrack's master also on standard error (the
        host may not read the log: pythonfmu forwards it only with debug logging on)."""
        self.log(message, Fmi2Status.error)
        if not self.in_master:
            try:
                print(f"error: FMU instance {self.instance_name}: {message}", file=sys.stderr)
            except Exception:  # noqa: BLE001 - a closed stderr must not fail the FMU
                pass

    def _fail(self, where: str, error: BaseException) -> None:
        """Report the failure; outside quadtrack's master also end the call with fmi2Fatal
        (pythonfmu has no fmi2Error from Python), so that no host mistakes it for a normal
        end."""
        message = self._failure(where, error)
        if not self.in_master and where.startswith("step"):
            raise RuntimeError(message) from None

    def exit_initialization_mode(self):
        self._initialize_model()

    def terminate(self):
        self._guard_exit()

    def do_step(self, current_time: float, step_size: float) -> bool:
        if self.failed:
            # Initialization (or an earlier step) failed: refuse every step (fmi2Discard),
            # without raising again: pythonfmu survives one fatal status, not a second one.
            self.log(f"{self.modelName}: not stepping after an earlier failure", Fmi2Status.error)
            if not self.in_master and not self._fatal_sent:
                self._fatal_sent = True
                raise RuntimeError(f"{self.modelName}: not stepping after an earlier failure")
            return False
        return self._step_model(current_time, step_size)
