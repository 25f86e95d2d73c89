"""A three-axis MEMS inertial sensor (gyroscope or accelerometer) as datasheets describe it,
and the sample clock of a sensor that samples and holds at its own rate.

:class:`InertialSensor` turns the datasheet numbers into the constants of the per-sample
kernel :func:`fmus.kernels.mems.triad` (docs/sensors.md, "The inertial sensors")::

    y = (I + M) x + b0 + g(t) + w(t) + sigma n          per axis, every sample
    sigma   = N / sqrt(T)                                white noise of density N (ARW, VRW)
    g_k+1   = a g_k + sigma_g sqrt(1 - a^2) n',  a = exp(-T / tau)   bias instability
    sigma_g = B sqrt(2 ln 2 / pi) / sqrt(2 f_max)       (B: the datasheet's bias instability)
    w_k+1   = w_k + K sqrt(T) n''                        rate (acceleration) random walk K

T = 1 / rate is the sample interval. The Gauss-Markov process g is what a datasheet's "bias
instability" B measures: its Allan deviation peaks at ``sqrt(2 f_max) sigma_g`` (at tau =
1.89 tau_c; ``f_max`` = 0.19057 is the peak of the normalised Allan variance of a first-order
Gauss-Markov process), set here equal to the flat floor ``B sqrt(2 ln 2 / pi)`` = 0.664 B of
the IEEE Std 952 flicker model, so that an Allan plot of the static sensor shows the datasheet's
B. The turn-on bias b0 (per axis N(0, bias^2)), the scale factors (diagonal of M, N(0,
scale^2)) and the misalignments (off-diagonal of M, N(0, misalignment^2)) are drawn once, at
construction, in that order, then g starts from its stationary distribution N(0, sigma_g^2).
"""

from __future__ import annotations

import math
import random as _random

from ..kernels import mems as _mems
from ..model import PARAMETER, Var

#: the peak of f(u) = (1/u) (1 - (3 - 4 exp(-u) + exp(-2u)) / (2u)), the Allan variance of a
#: first-order Gauss-Markov process in units of 2 sigma_g^2, at u = tau / tau_c = 1.8926
GM_ALLAN_PEAK = 0.19056932905122503
#: the Allan deviation of the flicker floor per unit of bias instability B (IEEE Std 952)
FLICKER_FLOOR = math.sqrt(2.0 * math.log(2.0) / math.pi)
#: sigma_g per unit of B: the Gauss-Markov process whose Allan peak is the flicker floor
GM_SIGMA_PER_B = FLICKER_FLOOR / math.sqrt(2.0 * GM_ALLAN_PEAK)

#: the error parameters of one triad: suffix, description, unit (``{u}``: the sensor's unit)
ERRORS = (
    ("rate", "output data rate (samples held in between)", "Hz"),
    ("noise_density", "white noise density N ({walk}: sigma = N sqrt(rate) per sample)",
     "{u}/sqrt(Hz)"),
    ("bias", "turn-on bias, 1 sigma per axis (drawn once per seed)", "{u}"),
    ("bias_instability", "bias instability B (the Allan floor, 0.664 B; a Gauss-Markov bias)",
     "{u}"),
    ("bias_time", "correlation time of the bias instability's Gauss-Markov process", "s"),
    ("random_walk", "bias random walk density K (Allan deviation K sqrt(tau/3))",
     "{rw}"),
    ("scale", "scale-factor error, 1 sigma per axis (drawn once per seed)", "1"),
    ("misalignment", "axis misalignment, 1 sigma per off-diagonal element (drawn once)", "rad"),
)  # fmt: skip


def triad_parameters(
    prefix: str, what: str, units: tuple[str, str], walk: str, defaults
) -> tuple[Var, ...]:
    """The FMI parameters ``<prefix>_<suffix>`` of one triad (:data:`ERRORS`), with their
    ``defaults`` in the order of :data:`ERRORS`; ``units``: the sensor's and its random
    walk's (``("rad/s", "rad/s2/sqrt(Hz)")``), ``walk`` the white noise's name (ARW, VRW)."""
    unit, walk_unit = units
    return tuple(
        Var(f"{prefix}_{suffix}", PARAMETER, default, f"{what}: {text.format(walk=walk)}",
            template.format(u=unit, rw=walk_unit))
        for (suffix, text, template), default in zip(ERRORS, defaults, strict=True)
    )  # fmt: skip


class InertialSensor:
    """One three-axis gyroscope or accelerometer: its draws from its own generator, the
    constants of :func:`fmus.kernels.mems.triad` and its sample-and-hold clock.

    ``values``: the model's parameter values by name, ``prefix`` the sensor's
    (``"gyro"``, ``"acc"``), ``seed`` a string seed of its own generator.
    """

    def __init__(self, values: dict, prefix: str, seed: str):
        get = {suffix: float(values[f"{prefix}_{suffix}"]) for suffix, _, _ in ERRORS}
        self.clock = SampleClock(get["rate"])
        period = self.clock.period
        self.rng = rng = _random.Random(seed)
        gauss = rng.gauss
        bias = [get["bias"] * gauss() if get["bias"] else 0.0 for _ in range(3)]
        scale = [get["scale"] * gauss() if get["scale"] else 0.0 for _ in range(3)]
        mis = get["misalignment"]
        matrix = [0.0] * 9
        for i in range(3):
            matrix[4 * i] = scale[i]
        for k in (1, 2, 3, 5, 6, 7):  # the off-diagonal elements, row by row
            matrix[k] = mis * gauss() if mis else 0.0
        sigma_g = GM_SIGMA_PER_B * get["bias_instability"]
        a = math.exp(-period / get["bias_time"]) if sigma_g else 0.0
        c_gm = sigma_g * math.sqrt(1.0 - a * a) if sigma_g else 0.0
        self.state = [sigma_g * gauss() if sigma_g else 0.0 for _ in range(3)] + [0.0] * 3
        misaligned = 1.0 if any(matrix) else 0.0
        self.constants = (get["noise_density"] / math.sqrt(period), a, c_gm,
                          get["random_walk"] * math.sqrt(period), *bias, *matrix, misaligned)
        self.turn_on_bias = tuple(bias)
        self.matrix = tuple(matrix)
        self.reading = (0.0, 0.0, 0.0)

    def sample(self, x: float, y: float, z: float) -> tuple[float, float, float]:
        """A new sample of the true (x, y, z): the reading, also kept in ``reading``."""
        rng = self.rng
        rx, ry, rz, rng.gauss_next = _mems.triad(
            x, y, z, self.constants, self.state, rng.random, rng.gauss_next
        )
        self.reading = reading = (rx, ry, rz)
        return reading


def check_triad(values: dict, prefix: str, require) -> None:
    """The parameter checks of one triad: a rate > 0, a correlation time > 0, every other
    error >= 0 (``require(condition, name, expected, value)``: fmus.model.require)."""
    for suffix, _, _ in ERRORS:
        name = f"{prefix}_{suffix}"
        value = values[name]
        if suffix in ("rate", "bias_time"):
            require(value > 0 and math.isfinite(value), name, "a finite number > 0", value)
        else:
            require(value >= 0 and math.isfinite(value), name, "a finite number >= 0", value)


class SampleClock:
    """When a sensor sampling at ``rate`` (Hz) takes a new sample: at t = 0 and whenever
    the simulated time reaches the next multiple of its period (at most once per model step:
    a rate above the step's is sampled every step). Time is counted in samples, not summed."""

    def __init__(self, rate: float):
        self.period = 1.0 / rate
        self.next_time = -1e-9  # when the next sample is due (less a rounding margin)

    def due(self, now: float) -> bool:
        """True, and the clock advanced, when a sample is due at time ``now``."""
        if now < self.next_time:
            return False
        period = self.period
        self.next_time = (math.floor(now / period + 1e-9) + 1) * period - 1e-9
        return True
