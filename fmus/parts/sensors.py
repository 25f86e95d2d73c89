"""The quadrotor's MEMS sensors: gyroscope, accelerometer, magnetometer, barometer and a
downward rangefinder, each sampled and held at its own rate from a seeded generator of its own
(docs/sensors.md). The part the Quadrotor calls after every step, with the true state.

* gyroscope, accelerometer (:class:`fmus.parts.mems.InertialSensor`): defaults of the Bosch
  BMI088 (noise densities of its datasheet; biases those of a calibrated unit of its class);
* magnetometer: ``m_b = R^T m_I + h + noise`` with the Earth field
  ``m_I = F (cos I cos D, cos I sin D, -sin I)`` (z up: the field dips below the horizontal by
  the inclination I; D is the angle of its horizontal part from the inertial x axis, about +z)
  and a residual hard-iron bias h drawn once;
* barometer: the altitude z plus a drift (a Gauss-Markov process from 0 at the start: the
  barometer is zeroed on the ground) and white noise;
* rangefinder: the slant range ``z / (cos(phi) cos(theta))`` to the flat ground z = 0 along
  the body's -z axis, plus white noise, valid between its minimum and maximum range (outside
  it the reading is the nearer limit, without noise, and ``range_valid`` is false).

A sensor whose every error is zero outputs the truth exactly; the generators are
``random.Random("<sensor>-<seed>")`` (string seeds: the same stream on every machine), so that
adding a sensor, or changing one's errors, changes no other output by a bit.
"""

from __future__ import annotations

import math
import random as _random

from ..model import OUTPUT, PARAMETER, Var, outputs
from .mems import InertialSensor, SampleClock, check_triad, triad_parameters

G0 = 9.80665  # standard gravity: datasheets' g and mg
DEG = math.pi / 180.0

#: Bosch BMI088 gyroscope (docs/sensors.md, "Datasheet numbers"), in the order of
#: fmus.parts.mems.ERRORS: rate, noise density 0.014 deg/s/sqrt(Hz), turn-on bias 0.15 deg/s
#: (the residual of a calibration at rest, the datasheet's 0.015 deg/s/K over 10 K), bias
#: instability 5 deg/h (the datasheet's 2 deg/h raised to a calibrated consumer part's floor),
#: its correlation time, no rate random walk, 0.3 % scale factor, 1 mrad misalignment
GYRO_BMI088 = (1000.0, 0.014 * DEG, 0.15 * DEG, 5.0 * DEG / 3600.0, 300.0, 0.0, 0.003, 0.001)
#: Bosch BMI088 accelerometer: noise density 190 micro-g/sqrt(Hz), residual bias 3 mg per
#: axis, bias instability 0.1 mg (assumed: not in the datasheet), its correlation time, no
#: random walk, 0.3 % scale factor, 1 mrad misalignment
ACC_BMI088 = (1000.0, 190e-6 * G0, 3e-3 * G0, 0.1e-3 * G0, 100.0, 0.0, 0.003, 0.001)

PARAMETERS = (
    *triad_parameters("gyro", "gyroscope", ("rad/s", "rad/s2/sqrt(Hz)"), "angle random walk",
                      GYRO_BMI088),
    *triad_parameters("acc", "accelerometer", ("m/s2", "m/s3/sqrt(Hz)"),
                      "velocity random walk", ACC_BMI088),
    Var("mag_rate", PARAMETER, 100.0, "magnetometer: output data rate (samples held)", "Hz"),
    Var("mag_field", PARAMETER, 50e-6, "magnetometer: Earth field intensity F", "T"),
    Var("mag_declination", PARAMETER, 0.0,
        "magnetometer: angle D of the field's horizontal part from the inertial x axis, "
        "about +z", "rad"),
    Var("mag_inclination", PARAMETER, 60.0 * DEG,
        "magnetometer: inclination I, the field's dip below the horizontal", "rad"),
    Var("mag_noise", PARAMETER, 0.3e-6, "magnetometer: white noise, 1 sigma per sample", "T"),
    Var("mag_hard_iron", PARAMETER, 1.0e-6,
        "magnetometer: residual hard-iron bias, 1 sigma per axis (drawn once per seed)", "T"),
    Var("baro_rate", PARAMETER, 50.0, "barometer: output data rate (samples held)", "Hz"),
    Var("baro_noise", PARAMETER, 0.1, "barometer: white noise, 1 sigma per sample", "m"),
    Var("baro_drift", PARAMETER, 0.5,
        "barometer: drift, stationary 1 sigma of its Gauss-Markov process (0 at the start)",
        "m"),
    Var("baro_drift_time", PARAMETER, 300.0, "barometer: correlation time of the drift", "s"),
    Var("range_rate", PARAMETER, 100.0, "rangefinder: output data rate (samples held)", "Hz"),
    Var("range_noise", PARAMETER, 0.02, "rangefinder: white noise, 1 sigma per sample", "m"),
    Var("range_min", PARAMETER, 0.1, "rangefinder: shortest valid range", "m"),
    Var("range_max", PARAMETER, 12.0, "rangefinder: longest valid range", "m"),
)  # fmt: skip

OUTPUTS = (
    *outputs("MEMS gyroscope: body rates with bias, scale factor, misalignment and noise",
             "gyro_x gyro_y gyro_z", "rad/s"),
    *outputs("MEMS accelerometer: specific force R^T (xi'' + g e3) with its errors, body frame",
             "acc_x acc_y acc_z", "m/s2"),
    *outputs("magnetometer: Earth field with hard iron and noise, body frame",
             "mag_x mag_y mag_z", "T"),
    Var("baro_alt", OUTPUT, 0.1, "barometer: altitude z with drift and noise", "m"),
    Var("range", OUTPUT, 0.1,
        "rangefinder: slant range to the ground along -z_body (a limit when not valid)", "m"),
    Var("range_valid", OUTPUT, True, "rangefinder: the range is within its limits", type=bool),
)  # fmt: skip


def check(values: dict, require) -> None:
    """Every sensor parameter, one line naming a bad one (``require``: fmus.model.require)."""
    check_triad(values, "gyro", require)
    check_triad(values, "acc", require)
    for name in ("mag_rate", "baro_rate", "range_rate", "baro_drift_time", "range_max"):
        value = values[name]
        require(value > 0 and math.isfinite(value), name, "a finite number > 0", value)
    for name in ("mag_field", "mag_noise", "mag_hard_iron", "baro_noise", "baro_drift",
                 "range_noise", "range_min"):  # fmt: skip
        value = values[name]
        require(value >= 0 and math.isfinite(value), name, "a finite number >= 0", value)
    for name in ("mag_declination", "mag_inclination"):
        value = values[name]
        require(math.isfinite(value), name, "a finite number", value)
    require(values["range_min"] <= values["range_max"], "range_min",
            f"<= range_max ({values['range_max']})", values["range_min"])  # fmt: skip


class Sensors:
    """The five sensors of one Quadrotor, from its parameter values and ``seed``."""

    def __init__(self, values: dict, seed: int):
        self.gyro = InertialSensor(values, "gyro", f"gyroscope-{seed}")
        self.acc = InertialSensor(values, "acc", f"accelerometer-mems-{seed}")
        F, D, I = values["mag_field"], values["mag_declination"], values["mag_inclination"]
        self.field = (F * math.cos(I) * math.cos(D), F * math.cos(I) * math.sin(D),
                      -F * math.sin(I))  # fmt: skip
        self._mag_rng = _random.Random(f"magnetometer-{seed}")
        hard = values["mag_hard_iron"]
        self.hard_iron = tuple(hard * self._mag_rng.gauss() if hard else 0.0 for _ in range(3))
        self._mag_noise = values["mag_noise"]
        self._mag_clock = SampleClock(values["mag_rate"])
        self._baro_rng = _random.Random(f"barometer-{seed}")
        self._baro_noise = values["baro_noise"]
        sigma, tau = values["baro_drift"], values["baro_drift_time"]
        self._baro_clock = SampleClock(values["baro_rate"])
        a = math.exp(-self._baro_clock.period / tau)
        self._baro_a, self._baro_c = a, sigma * math.sqrt(1.0 - a * a)
        self.baro_drift = 0.0
        self._range_rng = _random.Random(f"rangefinder-{seed}")
        self._range_noise = values["range_noise"]
        self._range_limits = (values["range_min"], values["range_max"])
        self._range_clock = SampleClock(values["range_rate"])

    def sample(self, now: float, state, force, out: dict) -> None:
        """The readings due at time ``now`` written into ``out`` (the model's ``__dict__``),
        the others held: ``state`` the plant's (x y z vx vy vz phi theta psi p q r), ``force``
        the true specific force in the body frame."""
        if self.gyro.clock.due(now):
            out["gyro_x"], out["gyro_y"], out["gyro_z"] = self.gyro.sample(*state[9:12])
        if self.acc.clock.due(now):
            out["acc_x"], out["acc_y"], out["acc_z"] = self.acc.sample(*force)
        if self._mag_clock.due(now):
            out["mag_x"], out["mag_y"], out["mag_z"] = self._magnetometer(state)
        if self._baro_clock.due(now):
            out["baro_alt"] = self._barometer(state[2])
        if self._range_clock.due(now):
            self._rangefinder(state, out)

    def _magnetometer(self, state) -> tuple[float, float, float]:
        """``R^T m_I + h + noise``, R = Rz(psi) Ry(theta) Rx(phi) (written out: the plant's
        FMU bundles nothing of estimators/, where estimators.geometry.rotation_zyx is)."""
        cf, sf = math.cos(state[6]), math.sin(state[6])
        ct, st = math.cos(state[7]), math.sin(state[7])
        cp, sp = math.cos(state[8]), math.sin(state[8])
        mx, my, mz = self.field
        body = (  # the columns of R dotted with m_I
            cp * ct * mx + sp * ct * my - st * mz,
            (cp * st * sf - sp * cf) * mx + (sp * st * sf + cp * cf) * my + ct * sf * mz,
            (cp * st * cf + sp * sf) * mx + (sp * st * cf - cp * sf) * my + ct * cf * mz,
        )
        gauss, sigma = self._mag_rng.gauss, self._mag_noise
        return tuple(b + h + (sigma * gauss() if sigma else 0.0)
                     for b, h in zip(body, self.hard_iron))  # fmt: skip

    def _barometer(self, z: float) -> float:
        """``z + drift + noise``, the drift a Gauss-Markov step (exact at the interval)."""
        gauss = self._baro_rng.gauss
        if self._baro_c:
            self.baro_drift = self._baro_a * self.baro_drift + self._baro_c * gauss()
        noise = self._baro_noise * gauss() if self._baro_noise else 0.0
        return z + self.baro_drift + noise

    def _rangefinder(self, state, out: dict) -> None:
        """The slant range ``z / (cos(phi) cos(theta))`` plus noise within the limits, else
        the nearer limit (not valid)."""
        tilt = math.cos(state[6]) * math.cos(state[7])
        noise = self._range_noise * self._range_rng.gauss() if self._range_noise else 0.0
        low, high = self._range_limits
        slant = state[2] / tilt if tilt > 0.0 else math.inf
        valid = low <= slant <= high
        out["range_valid"] = valid
        out["range"] = slant + noise if valid else (low if slant < low else high)
