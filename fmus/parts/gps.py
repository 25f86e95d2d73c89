"""The GPS receiver's rate and its slowly varying position error (docs/sensors.md, "GPS").

The plant's GPS outputs (``gps_x .. gps_vz``) are the truth plus white noise of
``gps_pos_noise`` and ``gps_vel_noise`` drawn every step (fmus/kernels/plant.py). A real
receiver (a u-blox M8/M9 class module: 5-10 Hz, velocity 0.05 m/s, position 1.5-2.5 m CEP)
also

* publishes at its own rate, ``gps_rate`` (the outputs held in between; 0: every step), and
* has a position error of metres that is correlated over minutes (the satellites'
  geometry, the atmosphere, multipath), here a first-order Gauss-Markov process per axis of
  stationary standard deviation ``gps_drift`` (horizontal) and ``gps_drift_z`` (vertical)
  and correlation time ``gps_drift_time``, sampled exactly at the receiver's rate and started
  from its stationary distribution::

      d_k+1 = a d_k + sigma sqrt(1 - a^2) n,   a = exp(-T / tau),   d_0 = sigma n_0

The drift draws from a generator of its own (``random.Random("gps-drift-<seed>")``) and the
held samples are the white-noise outputs of the sample instants, so that with the defaults
(all 0) nothing changes, and with them no other output changes by a bit.
"""

from __future__ import annotations

import math
import random

from ..model import PARAMETER, Var
from .mems import SampleClock

PARAMETERS = (
    Var("gps_rate", PARAMETER, 0.0, "GPS output rate (samples held); 0: every step", "Hz"),
    Var("gps_drift", PARAMETER, 0.0,
        "GPS horizontal position error, Gauss-Markov, stationary 1 sigma per axis", "m"),
    Var("gps_drift_z", PARAMETER, 0.0,
        "GPS vertical position error, Gauss-Markov, stationary 1 sigma", "m"),
    Var("gps_drift_time", PARAMETER, 100.0, "correlation time of the GPS position error", "s"),
)  # fmt: skip
NON_NEGATIVE = ("gps_rate", "gps_drift", "gps_drift_z")
POSITIVE = ("gps_drift_time",)

_NAMES = ("gps_x", "gps_y", "gps_z", "gps_vx", "gps_vy", "gps_vz")


class GpsReceiver:
    """Holds the GPS outputs between the receiver's samples and adds the drift."""

    def __init__(self, values: dict, seed: int):
        rate = values["gps_rate"]
        self.active = rate > 0.0 or values["gps_drift"] > 0.0 or values["gps_drift_z"] > 0.0
        self._clock = SampleClock(rate) if rate > 0.0 else None
        period = 1.0 / rate if rate > 0.0 else None
        self._sigmas = (values["gps_drift"],) * 2 + (values["gps_drift_z"],)
        self._rng = random.Random(f"gps-drift-{seed}")
        self._tau = values["gps_drift_time"]
        self._period = period
        self.drift = [s * self._rng.gauss(0.0, 1.0) if s else 0.0 for s in self._sigmas]
        self._held = None
        self._last = None

    def publish(self, now: float, out: dict) -> None:
        """The outputs of ``now`` in ``out`` (the model's ``__dict__``): a new sample with the
        drift when one is due, else the last one held."""
        if not self.active:
            return
        if self._clock is not None and not self._clock.due(now) and self._held is not None:
            out.update(zip(_NAMES, self._held))
            return
        if self._last is not None:  # the drift over the time since the last sample
            a = math.exp(-(now - self._last) / self._tau)
            c = math.sqrt(1.0 - a * a)
            gauss = self._rng.gauss
            self.drift = [a * d + s * c * gauss(0.0, 1.0) if s else 0.0
                          for d, s in zip(self.drift, self._sigmas)]  # fmt: skip
        self._last = now
        sample = tuple(out[name] + (self.drift[i] if i < 3 else 0.0)
                       for i, name in enumerate(_NAMES))  # fmt: skip
        self._held = sample
        out.update(zip(_NAMES, sample))
