"""Test FMU: y' = k * u (explicit Euler), plus Integer and Boolean ports and a step counter."""

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability
from pythonfmu.variables import Boolean, Integer, Real

_GLOBALS_REFS = [globals()]


class QttIntegrator(Fmi2Slave):
    description = "integrator y' = k u; count of steps; flag_out = flag_in; n_out = 2 n_in"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        # pythonfmu 0.7.0 drops one reference to this module's dict per fmi2Instantiate that it
        # never took (see fmus/fmi_adapter.py): hold one per instance, or the process crashes.
        _GLOBALS_REFS.append(globals())
        self.k = 1.0
        self.y0 = 0.0
        self.y = 0.0
        self.u = 0.0
        self.count = 0
        self.n_in = 0
        self.n_out = 0
        self.flag_in = False
        self.flag_out = False
        self.seed = 0
        self.last_time = 0.0
        par, inp, out = Fmi2Causality.parameter, Fmi2Causality.input, Fmi2Causality.output
        tun, fix, dis = Fmi2Variability.tunable, Fmi2Variability.fixed, Fmi2Variability.discrete
        self.register_variable(Real("k", causality=par, variability=tun))
        self.register_variable(Real("y0", causality=par, variability=fix, setter=self._set_y0))
        self.register_variable(Integer("seed", causality=par, variability=fix))
        self.register_variable(Real("u", causality=inp))
        self.register_variable(Integer("n_in", causality=inp, variability=dis))
        self.register_variable(Boolean("flag_in", causality=inp, variability=dis))
        self.register_variable(Real("y", causality=out))
        self.register_variable(Real("last_time", causality=out))
        self.register_variable(Integer("count", causality=out, variability=dis))
        self.register_variable(Integer("n_out", causality=out, variability=dis))
        self.register_variable(Boolean("flag_out", causality=out, variability=dis))

    def _set_y0(self, value):
        self.y0 = value
        self.y = value

    def do_step(self, current_time, step_size):
        self.y += self.k * self.u * step_size
        self.count += 1
        self.n_out = 2 * self.n_in
        self.flag_out = self.flag_in
        self.last_time = current_time + step_size
        return True
