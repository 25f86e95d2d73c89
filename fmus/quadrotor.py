"""The quadrotor plant of section 3.1: full nonlinear 6-DOF rigid body, eq (1)-(8).

Frames (docs/conventions.md): inertial x, y horizontal and z up; body x forward, y left, z up;
R = Rz(psi) Ry(theta) Rx(phi). Rotor 1 sits on -y (right), 2 on +x (front), 3 on +y (left),
4 on -x (rear), so that eq (3) gives positive torques about +x and +y:

    U1 = b (w1^2 + w2^2 + w3^2 + w4^2)          total thrust along +z_body       (eq 3)
    U2 = l b (w3^2 - w1^2)                      roll torque about x_body         (eq 3)
    U3 = l b (w4^2 - w2^2)                      pitch torque about y_body        (eq 3)
    U4 = d (w1^2 - w2^2 + w3^2 - w4^2)          yaw torque about z_body          (eq 3)

Dynamics (eq 6), with the errata resolved as in docs/conventions.md ("The paper's errata and
how each is resolved"):

    m xi''   = R (0, 0, U1) - diag(kft) (xi' - v_wind) - (0, 0, m g) + f_dist   (eq 6-8)
    J Omega' = (U2, U3, U4) - Omega x J Omega - Omega x (0, 0, Jr Wr)
               - diag(kfa) Omega |Omega| + tau_dist,   Wr = -w1 + w2 - w3 + w4   (eq 6-7)
    (phi, theta, psi)' = E(phi, theta) Omega                                    (eq 5, 7)

The drag is linear in the velocity relative to the air, ``xi' - v_wind`` (inputs ``wind_x
wind_y wind_z``, 0 in still air): a rotor's drag (blade flapping and induced drag) is linear
in its airspeed, about 0.1-0.3 N s/m for a quadrotor of this size (the defaults: 0.2); the
Wind FMU gives the air's velocity, and this one term is the whole aerodynamic force, in still
air and in wind (docs/wind.md). Since eq (3) already carries the arm length l in U2 and U3,
the torque is U2 itself: the b1 = l/Ixx of eq (7) becomes 1/Ixx (the l is not applied
twice). The ground is the plane z = 0: the vehicle rests there (all velocities zero) while
the thrust does not lift its weight.
"""

from __future__ import annotations

import math
import random

from .kernels import plant as _plant
from .model import (
    OUTPUT,
    PARAMETER,
    Model,
    ModelError,
    Var,
    inputs,
    outputs,
    require,
    require_non_negative,
    require_positive,
)
from .parts import gps as _gps
from .parts import sensors as _sensors
from .parts.airframe import airframe_parameters

VARIABLES = (
    *inputs("commanded rotor speed", "w1 w2 w3 w4", "rad/s"),
    *inputs("external force disturbance, inertial frame", "fdx fdy fdz", "N"),
    *inputs("external torque disturbance, body frame", "tdx tdy tdz", "N.m"),
    *inputs("wind velocity, inertial frame: the drag acts on the velocity relative to it "
            "(0: still air)", "wind_x wind_y wind_z", "m/s"),
    *airframe_parameters(rotor_note="inputs are clipped"),
    Var("motor_tau", PARAMETER, 0.03,
        "first-order motor time constant (a small brushless motor: 20-50 ms), 0 = ideal motors",
        "s"),
    Var("x0", PARAMETER, 0.0, "initial position x", "m"),
    Var("y0", PARAMETER, 0.0, "initial position y", "m"),
    Var("z0", PARAMETER, 0.1, "initial altitude z (up)", "m"),
    Var("phi0", PARAMETER, 0.0, "initial roll", "rad"),
    Var("theta0", PARAMETER, 0.0, "initial pitch", "rad"),
    Var("psi0", PARAMETER, 0.0, "initial yaw", "rad"),
    Var("n_substeps", PARAMETER, 1, "RK4 sub-steps per communication step", type=int),
    Var("gps_pos_noise", PARAMETER, 0.0, "GPS position noise standard deviation", "m"),
    Var("gps_vel_noise", PARAMETER, 0.0, "GPS velocity noise standard deviation", "m/s"),
    Var("imu_att_noise", PARAMETER, 0.0, "IMU attitude noise standard deviation", "rad"),
    Var("imu_rate_noise", PARAMETER, 0.0, "IMU body-rate noise standard deviation", "rad/s"),
    Var("alt_noise", PARAMETER, 0.0, "altimeter noise standard deviation", "m"),
    Var("imu_acc_noise", PARAMETER, 0.0, "accelerometer noise standard deviation", "m/s2"),
    Var("seed", PARAMETER, 0, "seed of the sensor noise", type=int),
    Var("gps_denied_from", PARAMETER, -1.0,
        "GPS denied from this time on (its outputs frozen or garbage); < 0: never", "s"),
    Var("gps_denied_mode", PARAMETER, 0,
        "denied GPS: 0 outputs frozen at their last value, 1 garbage (random, +/-1 km, "
        "+/-100 m/s)", type=int),
    *outputs("true position, inertial frame", "x y z", "m"),
    *outputs("true velocity, inertial frame", "vx vy vz", "m/s"),
    *outputs("true attitude, ZYX Euler angles", "phi theta psi", "rad"),
    *outputs("true body rates", "p q r", "rad/s"),
    *outputs("true Euler angle rates", "phi_dot theta_dot psi_dot", "rad/s"),
    *outputs(
        "actual rotor speed after clipping and motor lag",
        "w1_actual w2_actual w3_actual w4_actual",
        "rad/s",
    ),
    Var("U1", OUTPUT, 0.0, "total thrust (eq 3)", "N"),
    Var("on_ground", OUTPUT, True, "resting on the ground plane z = 0", type=bool),
    *outputs("GPS position (its white noise, the drift; held at gps_rate)", "gps_x gps_y gps_z",
             "m"),
    *outputs("GPS velocity", "gps_vx gps_vy gps_vz", "m/s"),
    *outputs("IMU attitude", "imu_phi imu_theta imu_psi", "rad"),
    *outputs("IMU body rates", "imu_p imu_q imu_r", "rad/s"),
    Var("imu_psi_dot", OUTPUT, 0.0, "IMU yaw rate (Euler rate from the IMU rates)", "rad/s"),
    Var("alt", OUTPUT, 0.1, "altimeter: height above the ground plane", "m"),
    *outputs("accelerometer: specific force R^T (xi'' + g e3), body frame",
             "imu_ax imu_ay imu_az", "m/s2"),
    # the MEMS sensors (fmus/parts/sensors.py, docs/sensors.md), last: the variables above
    # keep their value references
    *_sensors.PARAMETERS,
    *_sensors.OUTPUTS,
    *_gps.PARAMETERS,  # the GPS receiver's rate and drift (fmus/parts/gps.py)
)  # fmt: skip


class QuadrotorModel(Model):
    """Quadrotor plant (eq 1-8) integrated with classic RK4, inputs held over a step."""

    description = "Nonlinear 6-DOF quadrotor plant (ICINCO 2022, section 3.1), z up, RK4"
    VARIABLES = VARIABLES
    #: the compiled-or-pure modules that compute this model (fmus.kernels)
    KERNELS = (_plant,)

    # -- set-up -------------------------------------------------------------------------------

    def initialize(self) -> None:
        require_positive(self, "m", "Ixx", "Iyy", "Izz", "b", "d", "l", "g")
        require_non_negative(
            self,
            "Jr",
            "kfax",
            "kfay",
            "kfaz",
            "kftx",
            "kfty",
            "kftz",
            "w_min",
            "motor_tau",
            "gps_pos_noise",
            "gps_vel_noise",
            "imu_att_noise",
            "imu_rate_noise",
            "alt_noise",
            "imu_acc_noise",
        )
        require(self.gps_denied_mode in (0, 1), "gps_denied_mode", "0 or 1", self.gps_denied_mode)
        require(math.isfinite(self.gps_denied_from), "gps_denied_from", "a finite number",
                self.gps_denied_from)  # fmt: skip
        require(self.w_min <= self.w_max, "w_min", f"<= w_max ({self.w_max})", self.w_min)
        require(self.n_substeps >= 1, "n_substeps", "an integer >= 1", self.n_substeps)
        require(abs(self.theta0) < math.pi / 2, "theta0", "|theta0| < pi/2", self.theta0)
        for name in ("x0", "y0", "z0", "phi0", "psi0"):
            value = getattr(self, name)
            require(math.isfinite(value), name, "a finite number", value)
        require(self.z0 >= 0, "z0", ">= 0 (the ground is z = 0)", self.z0)
        self._rng = random.Random(self.seed)
        # The accelerometer and the GPS garbage draw from streams of their own, so that adding
        # them changed no other output by a bit (the sensors above keep their draws).
        self._acc_rng = random.Random(f"accelerometer-{self.seed}")
        self._garbage_rng = random.Random(f"gps-garbage-{self.seed}")
        self._now = 0.0
        self._gps_held = None  # the GPS outputs frozen at denial
        self._sensors = None  # (output, truth, sigma) once the noise parameters are final
        self._constants = (self.m, self.Ixx, self.Iyy, self.Izz, self.Jr, self.kftx, self.kfty,
                           self.kftz, self.kfax, self.kfay, self.kfaz, self.g)  # fmt: skip
        self._disturbance = self._forces()
        z0 = self.z0
        self._state = (self.x0, self.y0, z0, 0.0, 0.0, 0.0,
                       self.phi0, self.theta0, self.psi0, 0.0, 0.0, 0.0)  # fmt: skip
        # The motors start at the commanded speeds (a lagged motor then follows later commands).
        self._motor = tuple(self._clip(w) for w in (self.w1, self.w2, self.w3, self.w4))
        self._landed = z0 == 0.0
        _sensors.check(self.__dict__, require)
        require_non_negative(self, *_gps.NON_NEGATIVE)
        require_positive(self, *_gps.POSITIVE)
        self._mems = _sensors.Sensors(self.__dict__, self.seed)
        self._gps = _gps.GpsReceiver(self.__dict__, self.seed)
        self._write_outputs(self.wrenches(*self._motor)[0])

    def _clip(self, w: float) -> float:
        return _plant.clip(w, self.w_min, self.w_max)

    # -- dynamics (fmus.kernels.plant: the same source, compiled when it can be) ----------

    def wrenches(self, w1: float, w2: float, w3: float, w4: float):
        """Eq (3): (U1, U2, U3, U4, Wr) from the rotor speeds."""
        return _plant.wrenches(w1, w2, w3, w4, self.b, self.l, self.d)

    def derivatives(self, s, U1, U2, U3, U4, Wr):
        """Time derivative of the state (x y z vx vy vz phi theta psi p q r), eq (5)-(8)."""
        return _plant.derivatives(tuple(s), (U1, U2, U3, U4, Wr), self._constants,
                                  self._disturbance)  # fmt: skip

    def _forces(self):
        """The disturbance and the wind, as the kernel takes them (fmus.kernels.plant)."""
        return (self.fdx, self.fdy, self.fdz, self.tdx, self.tdy, self.tdz,
                self.wind_x, self.wind_y, self.wind_z)  # fmt: skip

    def step(self, t: float, dt: float) -> None:
        self._disturbance = self._forces()
        s, motor, self._landed, U1, status = _plant.advance(
            self._state,
            self._motor,
            (self.w1, self.w2, self.w3, self.w4),
            dt,
            self.n_substeps,
            self.motor_tau,
            (self.b, self.l, self.d, self.w_min, self.w_max),
            self._constants,
            self._disturbance,
            self._landed,
        )
        if status == _plant.NON_FINITE:
            raise ModelError(f"state became non-finite at t={t + dt:.6g} s (diverged)")
        if status == _plant.SINGULAR:
            raise ModelError(
                f"pitch reached +/-90 deg at t={t + dt:.6g} s (Euler singularity)", "theta"
            )
        self._state = s
        self._motor = motor
        self._now = t + dt
        self._write_outputs(U1)  # U1 of the final motor speeds

    # -- outputs -------------------------------------------------------------------------------

    def _write_outputs(self, U1: float) -> None:
        values = self.__dict__
        if self._sensors is None:  # the noise parameters are final once initialized
            self._sensors = [float(values[sigma]) for _, _, sigma in self.SENSORS]
            self._acc_sigmas = [float(self.imu_acc_noise)] * 3
        denied = 0.0 <= self.gps_denied_from <= self._now + 1e-9
        if denied and self._gps_held is None:  # the last GPS outputs before the denial
            self._gps_held = tuple(values[name] for name in self.GPS)
        rng = self._rng
        out, rng.gauss_next = _plant.measure(
            self._state, self._motor, U1, self._sensors, rng.random, rng.gauss_next
        )
        values.update(zip(_plant.OUTPUTS, out))
        self.on_ground = self._landed
        force = _plant.specific_force(
            self._state, U1, self._constants, self._disturbance, self._landed
        )
        acc = self._acc_rng
        (self.imu_ax, self.imu_ay, self.imu_az), acc.gauss_next = _plant.sensors(
            list(force), self._acc_sigmas, acc.random, acc.gauss_next
        )
        self._mems.sample(self._now, self._state, force, values)
        self._gps.publish(self._now, values)
        if denied:
            self._deny_gps(values)

    def _deny_gps(self, values: dict) -> None:
        """The GPS outputs once denied: frozen at their last value before the denial, or
        garbage (uniform, +/-1 km and +/-100 m/s, a new draw every step)."""
        if self.gps_denied_mode == 0:
            values.update(zip(self.GPS, self._gps_held))
            return
        uniform = self._garbage_rng.uniform
        for name, held in zip(self.GPS, self._gps_held):
            spread = 1000.0 if name in self.GPS[:3] else 100.0
            values[name] = held + uniform(-spread, spread)

    #: the GPS outputs (gps_denied_from)
    GPS = ("gps_x", "gps_y", "gps_z", "gps_vx", "gps_vy", "gps_vz")

    #: (sensor output, true output, standard deviation parameter), in the order of the draws
    #: (that of fmus.kernels.plant.measure): sensor = truth + N(0, sigma^2), seeded; a zero
    #: sigma draws nothing (exact output); the draws are those of ``random.Random.gauss``
    SENSORS = (
        ("gps_x", "x", "gps_pos_noise"), ("gps_y", "y", "gps_pos_noise"),
        ("gps_z", "z", "gps_pos_noise"), ("gps_vx", "vx", "gps_vel_noise"),
        ("gps_vy", "vy", "gps_vel_noise"), ("gps_vz", "vz", "gps_vel_noise"),
        ("imu_phi", "phi", "imu_att_noise"), ("imu_theta", "theta", "imu_att_noise"),
        ("imu_psi", "psi", "imu_att_noise"), ("imu_p", "p", "imu_rate_noise"),
        ("imu_q", "q", "imu_rate_noise"), ("imu_r", "r", "imu_rate_noise"),
        ("imu_psi_dot", "psi_dot", "imu_rate_noise"), ("alt", "z", "alt_noise"),
    )  # fmt: skip
