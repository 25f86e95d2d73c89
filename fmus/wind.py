"""Wind: a mean wind, Dryden turbulence and a discrete 1-cosine gust, the velocity of the air
at the UAV (its outputs ``wx wy wz``, the Quadrotor's inputs ``wind_x wind_y wind_z``).

Conventions. The inertial frame is the plant's (x, y horizontal, **z up**). The mean wind of
speed ``wind_speed`` W >= 0 blows **towards** the direction ``wind_direction`` chi in the x-y
plane, measured from +x towards +y (chi = 0: the air moves along +x). The turbulence is
given in wind axes: u along the mean wind e_u = (cos chi, sin chi, 0), v lateral to its left
e_v = (-sin chi, cos chi, 0), w up e_w = (0, 0, 1). The wind velocity (outputs wx, wy, wz) is

    v_wind = (W + u_g + g(t) cos delta) e_u + (v_g + g(t) sin delta) e_v + w_g e_w

with (u_g, v_g, w_g) the turbulence, g(t) the gust and delta = ``gust_direction`` (relative to
the mean wind: 0 is a gust along it). The force the wind makes is the Quadrotor's: its drag is
linear in the velocity relative to the air, ``F = -diag(kft) (v_uav - v_wind)`` (its
``kftx kfty kftz``, 0.2 N.s/m by default: the rotors' drag), one model in still air and in
wind; this FMU gives the air's velocity only.

Dryden turbulence (MIL-F-8785C, atmospheric disturbances; the same forms in MIL-HDBK-1797,
which writes the lateral and vertical scale lengths as 2 L_v and 2 L_w). Frozen field: the
spatial frequency Omega times the speed ``V_ref`` at which the field passes the UAV is the time
frequency omega = Omega V (the airspeed of a flying aircraft; for a hovering rotorcraft, the
mean wind speed). With tau_i = L_i / V, each component is white noise (one-sided spectrum 1
per rad/s) through

    H_u(s) = sigma_u sqrt(2 L_u / (pi V)) / (1 + tau_u s)
    H_v(s) = sigma_v sqrt(L_v / (pi V)) (1 + sqrt(3) tau_v s) / (1 + tau_v s)^2     (same for w)

so that the one-sided power spectra (per rad/s, integral over omega > 0 equal to sigma^2) are

    Phi_u(omega) = sigma_u^2 (2 tau_u / pi) / (1 + (tau_u omega)^2)
    Phi_v(omega) = sigma_v^2 (tau_v / pi) (1 + 3 (tau_v omega)^2) / (1 + (tau_v omega)^2)^2

State-space form (a = 1 / tau, white noise eta of intensity pi: E[eta(t) eta(t')] =
pi delta(t - t'), which makes |H(j omega)|^2 the one-sided spectrum above):

    x1' = -a x1 + eta,   x2' = -a x2 + x1
    u_g = (K_u / tau_u) x1                                      K_u = sigma_u sqrt(2 tau_u / pi)
    v_g = (K_v / tau_v^2) (sqrt(3) tau_v x1 + (1 - sqrt(3)) x2)  K_v = sigma_v sqrt(tau_v / pi)

Discretization: **exact** for any step h (the white noise integrated exactly, not held):
x[k+1] = Phi x[k] + n[k] with Phi = exp(-a h) [[1, 0], [h, 1]] and n[k] ~ N(0, pi Q),

    Q = int_0^h exp(-2 a s) [[1, s], [s, s^2]] ds
      = [[P1 / b, P2 / b^2], [P2 / b^2, 2 P3 / b^3]],   b = 2 a,  Pn = P(n, b h)

(P(n, x) the regularized lower incomplete gamma function, by its series for x < 1), drawn as
the Cholesky factor of pi Q times standard normals of ``random.Random(seed)``. The sampled
series is then exactly the continuous process at the step instants, at 1 ms as at 10 ms. The
state starts from its stationary distribution (covariance pi [[1/(2a), 1/(4a^2)], [1/(4a^2),
1/(4a^3)]]): the turbulence is stationary from t = 0. A component with sigma = 0 draws nothing
(its output is exactly 0); the draws of the others then differ, as with the Quadrotor's noise.

Discrete gust: the full 1-cosine pulse, in time, rising and falling (the shape of the
certification gust of FAR/CS 25.341; MIL-F-8785C's discrete gust is its first half, rising to A
and held):

    g(t) = (A / 2) (1 - cos(2 pi (t - t0) / d))   for t0 <= t <= t0 + d,  0 otherwise

A = ``gust_amplitude`` (the peak, at t0 + d/2), t0 = ``gust_start``, d = ``gust_length``.

Timing: the outputs after the step from t to t + dt are the wind at t + dt (no input: the
Quadrotor, downstream, takes it in the same step, held over its step). With every intensity,
the gust and the mean wind 0 the wind is exactly zero (still air).
"""

from __future__ import annotations

import math
import random

from .model import (
    PARAMETER,
    Model,
    Var,
    outputs,
    require,
    require_non_negative,
    require_positive,
)

#: The parameters' bounds (their ``min`` and ``max``). Speeds [m/s]: a storm's; intensities
#: [m/s]: MIL-F-8785C's severe turbulence stays below 30 m/s; scale lengths [m]: its low and
#: high altitude forms lie between a few metres and 1750 ft (533 m); V_ref [m/s]: tau = L / V
#: stays below 1e5 s (the shaping filters' state variance grows as tau^3); the gust [s]: a
#: duration of a base step at least.
MAX_SPEED = 100.0
MAX_SIGMA = 30.0
MIN_SCALE, MAX_SCALE = 1.0, 1e4
MIN_V_REF = 0.1
MIN_GUST_LENGTH = 1e-3

VARIABLES = (
    Var("wind_speed", PARAMETER, 0.0, "mean wind speed", "m/s", low=0.0,
        high=MAX_SPEED),
    Var(
        "wind_direction",
        PARAMETER,
        0.0,
        "direction the mean wind blows to, in the x-y plane from +x towards +y",
        "rad",
    ),  # fmt: skip
    Var("sigma_u", PARAMETER, 0.0, "Dryden intensity, along the mean wind", "m/s",
        low=0.0, high=MAX_SIGMA),
    Var("sigma_v", PARAMETER, 0.0, "Dryden intensity, lateral (horizontal)", "m/s",
        low=0.0, high=MAX_SIGMA),
    Var("sigma_w", PARAMETER, 0.0, "Dryden intensity, vertical", "m/s", low=0.0,
        high=MAX_SIGMA),
    Var("L_u", PARAMETER, 100.0, "Dryden scale length, along the mean wind", "m",
        low=MIN_SCALE, high=MAX_SCALE),
    Var("L_v", PARAMETER, 100.0, "Dryden scale length, lateral (MIL-F-8785C form)", "m",
        low=MIN_SCALE, high=MAX_SCALE),
    Var("L_w", PARAMETER, 20.0, "Dryden scale length, vertical (MIL-F-8785C form)", "m",
        low=MIN_SCALE, high=MAX_SCALE),
    Var("V_ref", PARAMETER, 5.0, "speed of the frozen turbulence field past the UAV",
        "m/s", low=MIN_V_REF, high=MAX_SPEED),
    Var("gust_start", PARAMETER, 0.0, "start of the 1-cosine gust", "s"),
    Var("gust_length", PARAMETER, 1.0, "duration of the 1-cosine gust", "s",
        low=MIN_GUST_LENGTH),
    Var("gust_amplitude", PARAMETER, 0.0, "peak speed of the 1-cosine gust", "m/s",
        low=-MAX_SPEED, high=MAX_SPEED),
    Var(
        "gust_direction",
        PARAMETER,
        0.0,
        "direction the gust blows to, relative to wind_direction (0: along the mean wind)",
        "rad",
    ),  # fmt: skip
    Var("seed", PARAMETER, 0, "seed of the turbulence", type=int),
    *outputs("wind velocity, inertial frame", "wx wy wz", "m/s"),
)

SQRT3 = math.sqrt(3.0)


def incomplete_gamma_p(n: int, x: float) -> float:
    """P(n, x) = 1 - exp(-x) sum_{k<n} x^k / k!, the regularized lower incomplete gamma
    function of integer n >= 1, accurate also for small x (its series there)."""
    if x >= 1.0:
        term, total = 1.0, 1.0
        for k in range(1, n):
            term *= x / k
            total += term
        return 1.0 - math.exp(-x) * total
    term = 1.0
    for k in range(1, n + 1):
        term *= x / k  # x^n / n!
    total, k = term, n
    while term > 1e-17 * total:
        k += 1
        term *= x / k
        total += term
    return math.exp(-x) * total


def step_coefficients(tau: float, h: float):
    """(phi, l11, l21, l22) of the exact step of length ``h`` of the shaping filter's state
    (module docstring): x1 <- phi x1 + l11 n1, x2 <- phi (x2 + h x1) + l21 n1 + l22 n2."""
    a = 1.0 / tau
    b = 2.0 * a
    x = b * h
    q11 = math.pi * incomplete_gamma_p(1, x) / b
    q21 = math.pi * incomplete_gamma_p(2, x) / (b * b)
    q22 = math.pi * 2.0 * incomplete_gamma_p(3, x) / (b * b * b)
    l11 = math.sqrt(q11)
    l21 = q21 / l11
    l22 = math.sqrt(max(0.0, q22 - l21 * l21))
    return math.exp(-a * h), l11, l21, l22


class _Shaping:
    """One Dryden component: its two states, output gains and the cached step coefficients."""

    def __init__(self, sigma: float, length: float, speed: float, order: int, rng):
        self.sigma, self.order, self.rng = sigma, order, rng
        tau = self.tau = length / speed
        if order == 1:
            gain = sigma * math.sqrt(2.0 * tau / math.pi)  # H_u
            self.c1, self.c2 = gain / tau, 0.0
        else:
            gain = sigma * math.sqrt(tau / math.pi)  # H_v, H_w
            self.c1, self.c2 = gain * SQRT3 / tau, gain * (1.0 - SQRT3) / (tau * tau)
        self.x1 = self.x2 = 0.0
        self._h = None
        if sigma > 0.0:  # the stationary distribution (module docstring)
            s11 = math.sqrt(math.pi * tau / 2.0)
            s21 = math.pi * tau * tau / 4.0 / s11
            s22 = math.sqrt(math.pi * tau**3 / 8.0)
            n1 = rng.gauss(0.0, 1.0)
            self.x1 = s11 * n1
            if order == 2:
                self.x2 = s21 * n1 + s22 * rng.gauss(0.0, 1.0)

    def advance(self, h: float) -> None:
        if self.sigma == 0.0:
            return
        if h != self._h:
            self._h, self._coefficients = h, step_coefficients(self.tau, h)
        phi, l11, l21, l22 = self._coefficients
        gauss = self.rng.gauss
        n1 = gauss(0.0, 1.0)
        x1 = self.x1
        self.x1 = phi * x1 + l11 * n1
        if self.order == 2:
            self.x2 = phi * (self.x2 + h * x1) + l21 * n1 + l22 * gauss(0.0, 1.0)

    def value(self) -> float:
        if self.sigma == 0.0:
            return 0.0
        return self.c1 * self.x1 + self.c2 * self.x2


def gust(t: float, start: float, length: float, amplitude: float) -> float:
    """The 1-cosine gust g(t) (module docstring)."""
    if amplitude == 0.0 or t < start or t > start + length:
        return 0.0
    return 0.5 * amplitude * (1.0 - math.cos(2.0 * math.pi * (t - start) / length))


class WindModel(Model):
    """Mean wind + Dryden turbulence (exact discretization) + 1-cosine gust: the velocity of
    the air (see the module docstring)."""

    description = "Wind: mean, Dryden turbulence (MIL-F-8785C), 1-cosine gust"
    VARIABLES = VARIABLES

    def initialize(self) -> None:
        require_non_negative(self, "wind_speed", "sigma_u", "sigma_v", "sigma_w")
        require_positive(self, "L_u", "L_v", "L_w", "V_ref", "gust_length")
        for name in ("wind_direction", "gust_start", "gust_amplitude", "gust_direction"):
            value = getattr(self, name)
            require(math.isfinite(value), name, "a finite number", value)
        rng = random.Random(self.seed)
        self._components = (
            _Shaping(self.sigma_u, self.L_u, self.V_ref, 1, rng),
            _Shaping(self.sigma_v, self.L_v, self.V_ref, 2, rng),
            _Shaping(self.sigma_w, self.L_w, self.V_ref, 2, rng),
        )
        chi = self.wind_direction
        self._axes = (math.cos(chi), math.sin(chi))
        delta = self.gust_direction
        self._gust_axes = (math.cos(delta), math.sin(delta))
        self._write_outputs(0.0)

    def step(self, t: float, dt: float) -> None:
        for component in self._components:
            component.advance(dt)
        self._write_outputs(t + dt)

    def _write_outputs(self, t: float) -> None:
        u, v, w = (component.value() for component in self._components)
        g = gust(t, self.gust_start, self.gust_length, self.gust_amplitude)
        along = self.wind_speed + u + g * self._gust_axes[0]
        lateral = v + g * self._gust_axes[1]
        c, s = self._axes
        self.wx = along * c - lateral * s
        self.wy = along * s + lateral * c
        self.wz = w
