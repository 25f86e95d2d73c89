"""The MEMS sensors' per-sample numerics: one three-axis inertial sensor (gyroscope or
accelerometer) with its error model, and the normal draws it takes.

Free functions on plain floats, :mod:`math` only, typed for mypyc: the same source runs as
Python or compiled (``fmus.kernels``; docs/fmus.md, "Compiled kernels"). The model of one
sample (docs/sensors.md, "The inertial sensors") is, per axis i::

    y_i = x_i + (M x)_i + b0_i + g_i + w_i + sigma n_i
    g_i <- a g_i + c n'_i,           a = exp(-T/tau), c = sigma_g sqrt(1 - a^2)
    w_i <- w_i + d n''_i,            d = K sqrt(T)

with x the true value, M the fixed scale-factor and misalignment matrix, b0 the turn-on bias,
g the bias instability (a first-order Gauss-Markov process, discretised exactly at the sample
interval T), w the rate (or acceleration) random walk, sigma = N / sqrt(T) the white noise of
density N, and n, n', n'' independent standard normal draws. The class that computes the
constants from the datasheet numbers is :class:`fmus.parts.mems.InertialSensor`.
"""

from __future__ import annotations

import math
from collections.abc import Callable

_TWO_PI = math.tau


def _probe() -> None:
    """A function whose type tells whether this module runs compiled."""


#: True when this module is the mypyc-compiled extension, False when it runs as Python
COMPILED: bool = not hasattr(_probe, "__code__")

#: the constants of :func:`triad`, in order: sigma (white, per sample), a, c (Gauss-Markov),
#: d (random walk per sample), b0 x y z (turn-on bias), M row by row (9), misaligned (0 or 1)
TRIAD_CONSTANTS = 17


def normal(random: Callable[[], float], spare: float | None) -> tuple[float, float | None]:
    """One standard normal draw and the spare to keep: the draws of ``random.Random.gauss``
    (Box-Muller, the second value of each pair kept for the next call), with ``random`` the
    generator's ``random`` and ``spare`` its ``gauss_next``."""
    if spare is not None:
        return spare, None
    x2pi = random() * _TWO_PI
    g2rad = math.sqrt(-2.0 * math.log(1.0 - random()))
    return math.cos(x2pi) * g2rad, math.sin(x2pi) * g2rad


def triad(
    x: float,
    y: float,
    z: float,
    c: tuple[float, ...],
    state: list[float],
    random: Callable[[], float],
    spare: float | None,
) -> tuple[float, float, float, float | None]:
    """One sample of a three-axis sensor measuring (x, y, z): the module's model.

    ``c``: :data:`TRIAD_CONSTANTS` floats (see there); ``state``: the Gauss-Markov biases
    g x y z and the random walks w x y z, updated in place. The draws, axis by axis: the
    Gauss-Markov step, the random walk step, the white noise, each only where its constant is
    not zero. Returns the three readings and the generator's spare.
    """
    sigma = c[0]
    a = c[1]
    c_gm = c[2]
    d = c[3]
    if c[16] != 0.0:  # scale factor and misalignment: x + M x
        mx = x + (c[7] * x + c[8] * y + c[9] * z)
        my = y + (c[10] * x + c[11] * y + c[12] * z)
        mz = z + (c[13] * x + c[14] * y + c[15] * z)
    else:
        mx, my, mz = x, y, z
    out = [mx, my, mz]
    for i in range(3):
        if c_gm != 0.0:  # bias instability: first-order Gauss-Markov, exact at the interval
            n, spare = normal(random, spare)
            state[i] = a * state[i] + c_gm * n
        if d != 0.0:  # rate (acceleration) random walk
            n, spare = normal(random, spare)
            state[3 + i] = state[3 + i] + d * n
        value = out[i] + c[4 + i] + state[i] + state[3 + i]
        if sigma != 0.0:  # angle (velocity) random walk: white noise of density N
            n, spare = normal(random, spare)
            value = value + sigma * n
        out[i] = value
    return out[0], out[1], out[2], spare
