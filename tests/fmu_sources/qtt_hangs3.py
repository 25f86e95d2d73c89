"""The FMI 3.0 twin of ``qtt_hangs`` (pythonfmu3): y = t, and a hang of ``hang`` wall seconds
(a sleep, or with ``busy`` a busy loop in Python) in the lifecycle call ``where``:
1 enter_initialization_mode, 2 exit_initialization_mode, 3 terminate, 4 do_step from
``hang_at`` on, 0 nowhere. With ``QTT_HANG_INSTANTIATE`` set, every instance hangs in
fmi3InstantiateCoSimulation (its ``__init__``) for an hour; the
hang (``hang``, an hour by default: only the master's watchdog or a signal ends it)
begins by creating the file ``$QTT_HANG_MARKER`` when that is set."""

import os
import time

from pythonfmu3 import Boolean, Float64, Fmi3Slave, Fmi3StepResult, Int32
from pythonfmu3.enums import Fmi3Causality, Fmi3Variability

_GLOBALS_REFS = [globals()]


def _marker():
    """Create the file ``$QTT_HANG_MARKER`` (if set) as the hang begins: what a test waits
    for before it sends a signal (no sleep-based synchronisation)."""
    path = os.environ.get("QTT_HANG_MARKER")
    if path:
        open(path, "w").close()


class QttHangs3(Fmi3Slave):
    description = "hangs in enter/exit initialization, terminate or do_step (FMI 3.0)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        # the same compensating reference as qtt_hangs (pythonfmu3's loader drops one per
        # instantiation that it never took)
        _GLOBALS_REFS.append(globals())
        if os.environ.get("QTT_HANG_INSTANTIATE"):
            _marker()
            time.sleep(3600.0)
        self.where = 0
        self.hang = 3600.0
        self.hang_at = 0.005
        self.busy = False
        self.time = 0.0
        self.y = 0.0
        par, fix = Fmi3Causality.parameter, Fmi3Variability.fixed
        self.register_variable(
            Float64("time", causality=Fmi3Causality.independent,
                    variability=Fmi3Variability.continuous)
        )  # fmt: skip
        self.register_variable(Int32("where", causality=par, variability=fix))
        self.register_variable(Float64("hang", causality=par, variability=fix))
        self.register_variable(Float64("hang_at", causality=par, variability=fix))
        self.register_variable(Boolean("busy", causality=par, variability=fix))
        self.register_variable(Float64("y", causality=Fmi3Causality.output))

    def _hang(self):
        _marker()
        if not self.busy:
            time.sleep(self.hang)
            return
        end = time.monotonic() + self.hang
        while time.monotonic() < end:
            pass

    def enter_initialization_mode(self):
        if self.where == 1:
            self._hang()

    def exit_initialization_mode(self):
        if self.where == 2:
            self._hang()

    def terminate(self):
        if self.where == 3:
            self._hang()

    def do_step(self, current_time, step_size):
        if self.where == 4 and current_time >= self.hang_at - 1e-12:
            self._hang()
        self.time = current_time + step_size
        self.y = self.time
        return Fmi3StepResult()
