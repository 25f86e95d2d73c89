"""Test FMU: y = t until ``fail_at``; then ``mode`` 1 raises in do_step (pythonfmu: fatal),
2 outputs NaN, 3 returns False (discard)."""

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability
from pythonfmu.variables import Integer, Real

_GLOBALS_REFS = [globals()]


class QttFaulty(Fmi2Slave):
    description = "fails at fail_at: raise (1), NaN output (2) or discard (3)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        # pythonfmu 0.7.0 drops one reference to this module's dict per fmi2Instantiate that it
        # never took (see fmus/fmi_adapter.py): hold one per instance, or the process crashes.
        _GLOBALS_REFS.append(globals())
        self.fail_at = 0.01
        self.mode = 1
        self.y = 0.0
        par = Fmi2Causality.parameter
        self.register_variable(Real("fail_at", causality=par, variability=Fmi2Variability.fixed))
        self.register_variable(Integer("mode", causality=par, variability=Fmi2Variability.fixed))
        self.register_variable(Real("y", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        if current_time >= self.fail_at - 1e-12:
            if self.mode == 1:
                raise RuntimeError("deliberate failure in do_step")
            if self.mode == 2:
                self.y = float("nan")
                return True
            return False
        self.y = current_time + step_size
        return True
