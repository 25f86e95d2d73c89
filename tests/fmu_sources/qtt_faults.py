"""Fault-injection test FMU: y = t, and at ``fail_at`` (or in a lifecycle call) ``mode``:
1 raise in do_step, 2 return a failed step (discard), 3 output NaN, 4 hang in do_step
(sleep ``hang`` s, past the master's watchdog), 5 raise in enter_initialization_mode,
6 raise in exit_initialization_mode, 7 raise in terminate, 0 no fault."""

import time

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability
from pythonfmu.variables import Integer, Real

_GLOBALS_REFS = [globals()]


class QttFaults(Fmi2Slave):
    description = "fault injection: raise, discard, NaN, hang, raise in init or terminate"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        # pythonfmu 0.7.0 drops one reference to this module's dict per fmi2Instantiate that it
        # never took (see fmus/fmi_adapter.py): hold one per instance, or the process crashes.
        _GLOBALS_REFS.append(globals())
        self.fail_at = 0.01
        self.mode = 0
        self.hang = 30.0
        self.y = 0.0
        par, fix = Fmi2Causality.parameter, Fmi2Variability.fixed
        self.register_variable(Real("fail_at", causality=par, variability=fix))
        self.register_variable(Integer("mode", causality=par, variability=fix))
        self.register_variable(Real("hang", causality=par, variability=fix))
        self.register_variable(Real("y", causality=Fmi2Causality.output))

    def enter_initialization_mode(self):
        if self.mode == 5:
            raise RuntimeError("deliberate failure in enter_initialization_mode")

    def exit_initialization_mode(self):
        if self.mode == 6:
            raise RuntimeError("deliberate failure in exit_initialization_mode")

    def terminate(self):
        if self.mode == 7:
            raise RuntimeError("deliberate failure in terminate")

    def do_step(self, current_time, step_size):
        if self.mode in (1, 2, 3, 4) and current_time >= self.fail_at - 1e-12:
            if self.mode == 1:
                raise RuntimeError("deliberate failure in do_step")
            if self.mode == 2:
                return False
            if self.mode == 3:
                self.y = float("nan")
                return True
            time.sleep(self.hang)
        self.y = current_time + step_size
        return True
