"""Hang-injection test FMU: y = t, and a hang of ``hang`` wall seconds (a sleep, or with
``busy`` an endless-looking busy loop in Python) in the lifecycle call ``where``:
1 enter_initialization_mode, 2 exit_initialization_mode, 3 terminate, 4 do_step from
``hang_at`` on, 0 nowhere. With the environment variable ``QTT_HANG_INSTANTIATE`` set, every
instance hangs in fmi2Instantiate (its ``__init__``: parameters are not set yet) for an hour; the
hang (``hang``, an hour by default: only the master's watchdog or a signal ends it)
begins by creating the file ``$QTT_HANG_MARKER`` when that is set."""

import os
import time

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability
from pythonfmu.variables import Boolean, Integer, Real

_GLOBALS_REFS = [globals()]


def _marker():
    """Create the file ``$QTT_HANG_MARKER`` (if set) as the hang begins: what a test waits
    for before it sends a signal (no sleep-based synchronisation)."""
    path = os.environ.get("QTT_HANG_MARKER")
    if path:
        open(path, "w").close()


class QttHangs(Fmi2Slave):
    description = "hangs in enter/exit initialization, terminate or do_step"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        # pythonfmu 0.7.0 drops one reference to this module's dict per fmi2Instantiate that it
        # never took (see fmus/fmi_adapter.py): hold one per instance, or the process crashes.
        _GLOBALS_REFS.append(globals())
        if os.environ.get("QTT_HANG_INSTANTIATE"):
            _marker()
            time.sleep(3600.0)
        self.where = 0
        self.hang = 3600.0
        self.hang_at = 0.005
        self.busy = False
        self.y = 0.0
        par, fix = Fmi2Causality.parameter, Fmi2Variability.fixed
        self.register_variable(Integer("where", causality=par, variability=fix))
        self.register_variable(Real("hang", causality=par, variability=fix))
        self.register_variable(Real("hang_at", causality=par, variability=fix))
        self.register_variable(Boolean("busy", causality=par, variability=fix))
        self.register_variable(Real("y", causality=Fmi2Causality.output))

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
        self.y = current_time + step_size
        return True
