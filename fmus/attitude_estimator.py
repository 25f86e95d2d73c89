"""AttitudeEstimator: roll, pitch, yaw, the bias-corrected body rates and the yaw rate from
the Quadrotor's MEMS gyroscope, accelerometer and magnetometer, aided by the GPS velocity
while it is good (an AHRS in the loop; docs/sensors.md, "The attitude estimator").

The maths is :class:`estimators.attitude.complementary.ComplementaryFilter` (a nonlinear
complementary filter on SO(3) with gyro-bias integral, velocity-aided while the GPS is in
use); this model reads its inputs once per step and writes its outputs:

    q' = q (0, omega_m - b + c) / 2,   b' = -k_I c_tilt - (k_mag / 4) c_yaw
    phi, theta, psi = ZYX angles of q;   (p, q, r) = omega_m - b
    psi' = (sin(phi) q + cos(phi) r) / cos(theta)                              (eq 5)

Wiring (docs/sensors.md, "Wiring"): ``uav.gyro_* -> gyro_*``, ``uav.acc_* -> acc_*``,
``uav.mag_* -> mag_*``, ``uav.gps_v* -> gps_v*``; its ``phi theta psi p q r psi_dot`` feed the
controller, the guidance and the vision estimator. ``gps_valid`` (true when unconnected) tells
it to ignore the GPS; it also refuses stale, implausible and inconsistent GPS samples itself
(:mod:`estimators.attitude.gps`). The first step with an accelerometer reading aligns it.
"""

from __future__ import annotations

from estimators.attitude.complementary import AttitudeParameters, ComplementaryFilter

from .model import (
    INPUT,
    OUTPUT,
    Model,
    Var,
    inputs,
    outputs,
    parameter_vars,
    require,
    require_non_negative,
    require_positive,
    table_values,
)

VARIABLES = (
    *inputs("gyroscope: measured body rates", "gyro_x gyro_y gyro_z", "rad/s"),
    *inputs("accelerometer: measured specific force, body frame", "acc_x acc_y acc_z", "m/s2"),
    *inputs("magnetometer: measured field, body frame (any unit)", "mag_x mag_y mag_z", "T"),
    *inputs("GPS velocity, inertial frame", "gps_vx gps_vy gps_vz", "m/s"),
    Var("gps_valid", INPUT, True, "the GPS may be used (false: ignored)", type=bool),
    *parameter_vars(AttitudeParameters),
    *outputs("estimated attitude, ZYX Euler angles (psi unwrapped)", "phi theta psi", "rad"),
    *outputs("bias-corrected body rates", "p q r", "rad/s"),
    Var("psi_dot", OUTPUT, 0.0, "estimated yaw Euler rate (eq 5)", "rad/s"),
    *outputs("gyro-bias estimate, body axes", "bias_x bias_y bias_z", "rad/s"),
    Var("gps_used", OUTPUT, False, "the GPS velocity aided the last step", type=bool),
    Var("aligned", OUTPUT, False, "the attitude is set from a first accelerometer reading",
        type=bool),
)  # fmt: skip

_GAINS = ("k_acc", "align_time", "align_gain", "vel_bandwidth", "k_mag", "bias_limit")


class AttitudeEstimatorModel(Model):
    """Complementary filter on SO(3) with gyro-bias integral, GPS-velocity aided."""

    description = "Attitude and gyro bias from gyroscope, accelerometer, magnetometer, GPS"
    VARIABLES = VARIABLES

    def initialize(self) -> None:
        require_non_negative(self, *_GAINS)
        require_positive(self, "acc_band", "gps_gate", "gps_max_accel", "gps_timeout", "g")
        require(abs(self.mag_declination) <= 10.0, "mag_declination", "a finite angle",
                self.mag_declination)  # fmt: skip
        self._filter = ComplementaryFilter(table_values(AttitudeParameters, self))
        self._filter.align(self._acc(), self._mag())
        self._write()

    def _acc(self):
        return self.acc_x, self.acc_y, self.acc_z

    def _mag(self):
        return self.mag_x, self.mag_y, self.mag_z

    def step(self, t: float, dt: float) -> None:
        self._filter.step(
            t + dt,
            dt,
            (self.gyro_x, self.gyro_y, self.gyro_z),
            self._acc(),
            self._mag(),
            (self.gps_vx, self.gps_vy, self.gps_vz),
            self.gps_valid,
        )
        self._write()

    def _write(self) -> None:
        f = self._filter
        self.phi, self.theta, self.psi = f.phi, f.theta, f.psi
        self.p, self.q, self.r, self.psi_dot = f.p, f.q_rate, f.r, f.psi_dot
        self.bias_x, self.bias_y, self.bias_z = f.bias
        self.gps_used, self.aligned = f.gps_used, f.aligned
