"""Test FMU: y = k * u + b, direct feedthrough (also in initialization mode), optionally
delayed by ``delay`` steps (then y is the value of k * u + b from ``delay`` steps before)."""

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability
from pythonfmu.variables import Integer, Real

_GLOBALS_REFS = [globals()]


class QttGain(Fmi2Slave):
    description = "gain y = k u + b with an optional delay of whole steps"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        # pythonfmu 0.7.0 drops one reference to this module's dict per fmi2Instantiate that it
        # never took (see fmus/fmi_adapter.py): hold one per instance, or the process crashes.
        _GLOBALS_REFS.append(globals())
        self.k = 1.0
        self.b = 0.0
        self.u = 0.0
        self.delay = 0
        self.history = []
        par, inp, out = Fmi2Causality.parameter, Fmi2Causality.input, Fmi2Causality.output
        self.register_variable(Real("k", causality=par, variability=Fmi2Variability.tunable))
        self.register_variable(Real("b", causality=par, variability=Fmi2Variability.tunable))
        self.register_variable(Integer("delay", causality=par, variability=Fmi2Variability.fixed))
        self.register_variable(Real("u", causality=inp))
        self.register_variable(Real("y", causality=out, getter=self._y))

    def _y(self):
        if self.delay == 0:
            return self.k * self.u + self.b
        if len(self.history) < self.delay:
            return self.b
        return self.history[-self.delay]

    def do_step(self, current_time, step_size):
        if self.delay:
            self.history.append(self.k * self.u + self.b)
            del self.history[: -self.delay]
        return True
