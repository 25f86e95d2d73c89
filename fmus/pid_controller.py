"""Cascaded PID controller: a drop-in replacement for the SlidingModeController.

Same inputs and outputs as :mod:`fmus.controller` (so a config swaps it with a one-line
change), the same nominal-model parameters (m, Ixx, ..., w_min, w_max, tilt_max), and the
same helpers of :mod:`fmus.controller`: the parameter check (:func:`check_nominal_model`),
the thrust of eq (26) (:func:`thrust_command`), the tilt limit with eq (11)
(:func:`attitude_references`), the rigid-body torque terms of eq (26)
(:func:`attitude_torques`) and the rotor mixing with priorities (:func:`write_commands`,
:func:`mix`). Errors are desired minus actual
(docs/conventions.md).

Outer loop (translation, inertial frame), one PID per axis on the error ``e`` with the
error rate ``de`` given by the guidance (computed from measured velocities, so the D term
acts on the measurement: no derivative kick when the set point jumps):

    a_x = kftx/m vx + x_d'' + kp_x e_x + ki_x I_x + kd_x D_x         (drag compensated as in eq 26)
    a_y = kfty/m vy + y_d'' + kp_y e_y + ki_y I_y + kd_y D_y
    a_z = g + kftz/m vz + z_d'' + kp_z e_z + ki_z I_z + kd_z D_z,   a_z >= 0
    U1  = m a_z / (cos(phi) cos(theta))                               (eq 26), clipped
    (phi_ref, theta_ref) from (m a_x, m a_y) with the tilt limit and eq (11)

(``x_d''``: the inputs ``ddx_d ddy_d ddz_d``, the desired acceleration, as the SMC's; 0 when
unconnected.)

Inner loop (attitude), a PID per angle with the derivative on the measured body rate
(``e_phi' = -p``, eq 9 small-angle kinematics, as the SMC), plus the same rigid-body
compensation terms as the SMC's eq (26):

    U2 = Ixx (kp_phi e_phi + ki_phi I_phi + kd_phi D_phi) - (Iyy - Izz) q r + Jr Wr q
         + kfax p|p|
    U3 = Iyy (... theta ...) - (Izz - Ixx) p r - Jr Wr p + kfay q|q|
    U4 = Izz (... psi ...)   - (Ixx - Iyy) p q + kfaz r|r|,   e_psi wrapped to [-pi, pi)

Integrals ``I = int e dt`` (forward Euler over each step, from the error at the start of the
step). Anti-windup, per loop: (1) clamping, ``|ki I| <= ilim`` (the integral's contribution
is bounded); (2) conditional integration: while the loop's command was saturated at the
previous step (tilt limit for x/y; thrust clipped, or a_z at 0, for z; torque reduced by the
mixer for phi/theta/psi), the integral only moves in the direction that leaves saturation.

Derivative filter: ``D`` is the error rate through a first-order low-pass of time constant
``tau`` (``D += dt/(tau + dt) (de - D)``, exact for ``tau = 0``), initialised to the first
value so that the start has no transient.

Gains (defaults): each loop on its double integrator ``e'' = -u`` with ``u = kp e + ki I +
kd e'`` has the characteristic polynomial ``s^3 + kd s^2 + kp s + ki``; it is placed at
``(s^2 + 2 zeta w s + w^2)(s + a)``: ``kd = 2 zeta w + a``, ``kp = w^2 + 2 zeta w a``,
``ki = w^2 a``. Attitude: w = 12 rad/s (as fast as the SMC's inner loop, lambda 12), zeta
0.8, a = 3; yaw: w = 5, zeta 0.9, a = 1; altitude: w = 2.5, zeta 0.9, a = 0.5; horizontal:
w = 1.5, zeta 0.9, a = 0.3 (a factor 8 below the attitude loop, so the cascade separates).

``S_*`` outputs (named as the SMC's sliding surfaces, for the same interface): the PD
combination ``S = de + (kp/kd) e`` of each loop, zero on the loop's ideal first-order error
dynamics; for the attitude loops ``de = -p, -q, -r``.
"""

from __future__ import annotations

import math
from operator import attrgetter

from estimators.geometry import wrap_angle

from .controller import (
    LOOP_UNITS,
    LOOPS,
    add_variation,
    attitude_references,
    attitude_torques,
    check_nominal_model,
    start_variation,
    thrust_command,
    write_commands,
)
from .controller import VARIABLES as SMC_VARIABLES
from .model import (
    PARAMETER,
    Model,
    Var,
    require_non_negative,
    require_positive,
)


def place(w: float, zeta: float, a: float) -> tuple[float, float, float]:
    """``(kp, ki, kd)``: ``s^3 + kd s^2 + kp s + ki = (s^2 + 2 zeta w s + w^2)(s + a)``."""
    return w * w + 2.0 * zeta * w * a, w * w * a, 2.0 * zeta * w + a


#: loop -> (w, zeta, a, integral limit [accel units], tau of the derivative filter [s])
DESIGN = {
    "x": (1.5, 0.9, 0.3, 1.0, 0.02),
    "y": (1.5, 0.9, 0.3, 1.0, 0.02),
    "z": (2.5, 0.9, 0.5, 4.0, 0.02),
    "phi": (12.0, 0.8, 3.0, 20.0, 0.004),
    "theta": (12.0, 0.8, 3.0, 20.0, 0.004),
    "psi": (5.0, 0.9, 1.0, 5.0, 0.01),
}
DEFAULT_GAINS = {
    loop: (*place(w, z, a), ilim, tau) for loop, (w, z, a, ilim, tau) in DESIGN.items()
}


def _gain_vars():
    out = []
    for loop in LOOPS:
        kp, ki, kd, ilim, tau = DEFAULT_GAINS[loop]
        u = LOOP_UNITS[loop]
        out += [
            Var(f"kp_{loop}", PARAMETER, kp, f"proportional gain, {loop} loop", "1/s2",
                tunable=True),
            Var(f"ki_{loop}", PARAMETER, ki, f"integral gain, {loop} loop", "1/s3",
                tunable=True),
            Var(f"kd_{loop}", PARAMETER, kd, f"derivative gain, {loop} loop", "1/s",
                tunable=True),
            Var(f"ilim_{loop}", PARAMETER, ilim,
                f"largest integral contribution |ki I|, {loop} loop (anti-windup)",
                f"{u}/s2", tunable=True),
            Var(f"tau_{loop}", PARAMETER, tau,
                f"time constant of the derivative low-pass, {loop} loop; 0 = unfiltered", "s"),
        ]  # fmt: skip
    return tuple(out)


def _smc_interface():
    """The SMC's inputs, outputs and nominal-model parameters (not its SMC gains)."""
    smc_gain = ("lambda_", "K_", "q_", "D_", "Phi_")
    return tuple(v for v in SMC_VARIABLES if not v.name.startswith(smc_gain))


VARIABLES = (*_smc_interface(), *_gain_vars())


#: loop -> getter of its gains (kp, ki, kd) from a model, in pid_law's order
_GAINS = {loop: attrgetter(f"kp_{loop}", f"ki_{loop}", f"kd_{loop}") for loop in LOOPS}


def pid_law(e, de, I, D, kp, ki, kd, feedforward=-0.0):
    """One loop's PID demand and its ``S_*`` output: ``(S, v)`` with

        v = feedforward + kp e + ki I + kd D        (D: the filtered error rate)
        S = de + (kp / kd) e                        (de: the unfiltered error rate)

    evaluated left to right in the order written; the default ``feedforward`` ``-0.0`` is the
    exact additive identity.
    """
    return de + kp / kd * e, feedforward + kp * e + ki * I + kd * D


def _clamp(v: float, lim: float) -> float:
    return lim if v > lim else (-lim if v < -lim else v)


class PidControllerModel(Model):
    """Cascaded PID (position PID -> attitude references -> attitude PID -> mixer)."""

    description = (
        "Cascaded PID controller with anti-windup and filtered derivative; same interface "
        "as SlidingModeController"
    )
    VARIABLES = VARIABLES

    def initialize(self) -> None:
        check_nominal_model(self)
        for loop in LOOPS:
            require_positive(self, f"kd_{loop}")
            require_non_negative(self, f"kp_{loop}", f"ki_{loop}", f"ilim_{loop}", f"tau_{loop}")
        self._w = (0.0, 0.0, 0.0, 0.0)
        self._I = dict.fromkeys(LOOPS, 0.0)
        self._D = None  # filtered error rates, set from the first inputs
        self._sat = dict.fromkeys(LOOPS, 0.0)  # sign of the saturation at the last step
        start_variation(self)
        self._compute(0.0)

    def step(self, t: float, dt: float) -> None:
        self._compute(dt)

    def _integrate(self, loop: str, e: float, dt: float) -> float:
        """Advance ``I`` of ``loop`` by ``e dt`` with clamping and conditional integration."""
        I = self._I[loop]
        if dt > 0.0:
            s = self._sat[loop]
            if not (s > 0.0 and e > 0.0) and not (s < 0.0 and e < 0.0):
                I += e * dt
            ki = getattr(self, f"ki_{loop}")
            if ki > 0.0:
                I = _clamp(I, getattr(self, f"ilim_{loop}") / ki)
            else:
                I = 0.0
            self._I[loop] = I
        return I

    def _filter(self, rates: dict, dt: float) -> dict:
        if self._D is None or dt <= 0.0:
            self._D = dict(rates)
            return self._D
        D = self._D
        for loop, de in rates.items():
            tau = getattr(self, f"tau_{loop}")
            D[loop] += dt / (tau + dt) * (de - D[loop])
        return D

    def _compute(self, dt: float) -> None:
        m, g = self.m, self.g
        p, q, r = self.p, self.q, self.r
        # the filters and integrals advance over the step from the inputs at its start; the
        # inner loop uses the references the outer loop computes just before it
        D = self._filter(
            {"x": self.dex, "y": self.dey, "z": self.dez, "phi": -p, "theta": -q, "psi": -r},
            dt,
        )

        # -- outer loop: altitude -> U1 ------------------------------------------------------
        I_z = self._integrate("z", self.ez, dt)
        S_z, a_z = pid_law(
            self.ez,
            self.dez,
            I_z,
            D["z"],
            *_GAINS["z"](self),
            g + self.kftz / m * self.vz + self.ddz_d,
        )  # PID + gravity and drag compensation (eq 26 U1 line) + the desired acceleration
        U1, clip = thrust_command(self, a_z)  # (eq 26)
        sat_z = clip if clip else (-1.0 if a_z < 0.0 else 0.0)

        # -- outer loop: horizontal -> attitude references ----------------------------------
        I_x = self._integrate("x", self.ex, dt)
        I_y = self._integrate("y", self.ey, dt)
        S_x, a_x = pid_law(
            self.ex, self.dex, I_x, D["x"], *_GAINS["x"](self), self.kftx / m * self.vx + self.ddx_d
        )
        S_y, a_y = pid_law(
            self.ey, self.dey, I_y, D["y"], *_GAINS["y"](self), self.kfty / m * self.vy + self.ddy_d
        )
        phi_ref, theta_ref, limited = attitude_references(
            m * a_x, m * a_y, U1, self.psi, self.tilt_max
        )  # (eq 26, eq 11) with the tilt limit
        self._sat["x"] = math.copysign(1.0, a_x) if limited else 0.0
        self._sat["y"] = math.copysign(1.0, a_y) if limited else 0.0
        self._sat["z"] = sat_z

        # -- inner loop: attitude -> U2, U3, U4 ----------------------------------------------
        e_phi = phi_ref - self.phi
        e_th = theta_ref - self.theta
        e_psi = wrap_angle(self.psi_d - self.psi)
        I_phi = self._integrate("phi", e_phi, dt)
        I_th = self._integrate("theta", e_th, dt)
        I_psi = self._integrate("psi", e_psi, dt)
        # (eq 9: Euler rates ~ body rates, so e' = -p, -q, -r)
        S_phi, v_phi = pid_law(e_phi, -p, I_phi, D["phi"], *_GAINS["phi"](self))
        S_th, v_th = pid_law(e_th, -q, I_th, D["theta"], *_GAINS["theta"](self))
        S_psi, v_psi = pid_law(e_psi, -r, I_psi, D["psi"], *_GAINS["psi"](self))
        U2_req, U3_req, U4_req = attitude_torques(self, v_phi, v_th, v_psi)  # PID + eq (26)

        # -- mixing (eq 3 inverted, priorities roll/pitch > thrust > yaw) and outputs --------
        surfaces = (S_x, S_y, S_z, S_phi, S_th, S_psi)
        _, U2, U3, U4 = write_commands(
            self, U1, U2_req, U3_req, U4_req, phi_ref, theta_ref, surfaces
        )
        for loop, want, got in (("phi", U2_req, U2), ("theta", U3_req, U3), ("psi", U4_req, U4)):
            cut = abs(got) < abs(want) * (1.0 - 1e-9) - 1e-12
            self._sat[loop] = math.copysign(1.0, want) if cut else 0.0
        add_variation(self)
