"""The height of the centre of mass above the ground from the downward rangefinder, levelled
with the estimated attitude, falling back to the barometer (plain floats; docs/sensors.md,
"The altimeter").

The rangefinder reads the slant range ``rho`` along -z_body to the (flat) ground; with the
estimated roll and pitch the height is

    h = rho cos(phi_hat) cos(theta_hat)

(a tilt error of delta changes it by about h delta tan(tilt): 0.1 mm at 4.4 m, 0.2 deg of
error and 5 deg of tilt). It is valid only within its range (below 12 m for a TFmini Plus
class lidar): above, during the search at 20 m, the barometer gives the height, with its
offset against the rangefinder learned while both read:

    d <- d + (1 - exp(-dt / tau)) (baro - h - d)    while the rangefinder is valid
    h = baro - d                                    otherwise (d held)

(``tau`` = ``offset_time``; the first valid range sets d at once; before any, d = 0: the
barometer is zeroed on the ground). The barometer's drift (tenths of a metre over minutes)
is then taken out as of the last rangefinder reading, and the switch at the rangefinder's
limit changes the height by the residual of d only (its white noise averaged over tau: 0.1
m / sqrt(50 Hz x 5 s) = 6 mm). A rangefinder reading on a tilt beyond ``max_tilt`` is not
used (a slant path this long may not end on flat ground).
"""

from __future__ import annotations

import math


class Altimeter:
    """The fusion of the module docstring; ``step`` once per model step, read ``height``,
    ``source`` (1 the rangefinder, 0 the barometer) and ``offset`` (d)."""

    def __init__(self, offset_time: float, max_tilt: float):
        if not (offset_time > 0.0 and math.isfinite(offset_time)):
            raise ValueError(f"offset_time = {offset_time}: expected a finite number > 0")
        if not 0.0 < max_tilt < 0.5 * math.pi:
            raise ValueError(f"max_tilt = {max_tilt}: expected in (0, pi/2)")
        self.offset_time = offset_time
        self._cos_max = math.cos(max_tilt)
        self.offset = 0.0
        self._learned = False
        self.height = 0.0
        self.source = 0

    def step(self, dt: float, rho: float, valid: bool, baro: float, phi: float, theta: float):
        level = math.cos(phi) * math.cos(theta)
        if valid and level >= self._cos_max:
            h = rho * level
            if self._learned:
                self.offset += -math.expm1(-dt / self.offset_time) * (baro - h - self.offset)
            else:
                self.offset, self._learned = baro - h, True
            self.height, self.source = h, 1
        else:
            self.height, self.source = baro - self.offset, 0
