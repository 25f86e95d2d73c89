"""A deliberately incompatible controller FMU (test_pid_controller.py): like the
SlidingModeController's interface but psi_d is missing, ex is an output instead of an input,
and w1 is an Integer instead of a Real."""

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real


class QttBadController(Fmi2Slave):
    author = "quadtrack tests"
    description = "incompatible controller (missing psi_d, ex an output, w1 an Integer)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.ex = 0.0
        self.w1 = 0
        self.register_variable(Real("ex", causality=Fmi2Causality.output))
        for name in ("ey ez dex dey dez phi theta psi p q r vx vy vz").split():
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=Fmi2Causality.input))
        self.register_variable(
            Integer("w1", causality=Fmi2Causality.output, variability=Fmi2Variability.discrete)
        )
        others = "w2 w3 w4 U1 U2 U3 U4 phi_ref theta_ref S_x S_y S_z S_phi S_theta S_psi"
        for name in others.split():
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        return True
