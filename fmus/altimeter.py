"""Altimeter: the height of the centre of mass above the ground from the Quadrotor's
rangefinder (levelled with the AttitudeEstimator's roll and pitch) and, beyond its range, its
barometer with the offset learned against the rangefinder (docs/sensors.md, "The
altimeter"; the maths: :mod:`estimators.attitude.altimeter`):

    alt = range cos(phi) cos(theta)     while range_valid (and the tilt below max_tilt)
    alt = baro_alt - d                  otherwise, d the low-passed baro_alt - alt of the above

Wiring (configs/parts/realistic.yaml): ``uav.range range_valid baro_alt`` and
``ahrs.phi theta`` in; ``alt`` to the vision estimator's and the guidance's ``alt`` (and the
guidance's ``z``, the height it holds in cross and search). It reads once per step; with
``multiple: 10`` in the configs (100 Hz, the rangefinder's rate).
"""

from __future__ import annotations

import math

from estimators.attitude.altimeter import Altimeter

from .model import INPUT, OUTPUT, PARAMETER, Model, Var, require, require_positive

VARIABLES = (
    Var("range", INPUT, 0.1, "rangefinder: slant range to the ground along -z_body", "m"),
    Var("range_valid", INPUT, False, "rangefinder: the range is within its limits", type=bool),
    Var("baro_alt", INPUT, 0.0, "barometer: altitude (zeroed on the ground)", "m"),
    Var("phi", INPUT, 0.0, "estimated roll", "rad"),
    Var("theta", INPUT, 0.0, "estimated pitch", "rad"),
    Var("offset_time", PARAMETER, 5.0,
        "time constant of the barometer's offset learned against the rangefinder", "s"),
    Var("max_tilt", PARAMETER, 0.6, "largest tilt at which the rangefinder is used", "rad"),
    Var("alt", OUTPUT, 0.0, "height of the centre of mass above the ground", "m"),
    Var("alt_source", OUTPUT, 0, "what alt is from: 1 the rangefinder, 0 the barometer",
        type=int),
    Var("baro_offset", OUTPUT, 0.0, "the barometer's offset d (baro_alt - alt, learned)", "m"),
)  # fmt: skip


class AltimeterModel(Model):
    """Rangefinder levelled by the estimated attitude, barometer beyond its range."""

    description = "Height above the ground: rangefinder with the attitude estimate, barometer"
    VARIABLES = VARIABLES

    def initialize(self) -> None:
        require_positive(self, "offset_time")
        require(0.0 < self.max_tilt < 0.5 * math.pi, "max_tilt", "in (0, pi/2)", self.max_tilt)
        self._filter = Altimeter(self.offset_time, self.max_tilt)
        self._compute(0.0)

    def _compute(self, dt: float) -> None:
        f = self._filter
        f.step(dt, self.range, self.range_valid, self.baro_alt, self.phi, self.theta)
        self.alt, self.alt_source, self.baro_offset = f.height, f.source, f.offset

    def step(self, t: float, dt: float) -> None:
        self._compute(dt)
