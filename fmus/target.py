"""The uncooperative ground target of section 2.2: a point moving on the ground plane z = 0.

The target is a unicycle: position (xt, yt), heading psit (from +x towards +y, unwrapped),
speed v >= 0 along the heading and turn rate w = psit'. Over one step the tangential
acceleration a = v' and the turn rate are held constant, and the motion is integrated
**exactly** (closed form below), so positions, velocities and accelerations agree to rounding:

    xt' = v cos(psit),  yt' = v sin(psit),  v' = a,  psit' = w
    vxt = v cos(psit),  vyt = v sin(psit)
    axt = a cos(psit) - v w sin(psit),  ayt = a sin(psit) + v w cos(psit)

Exact step of length h with v(s) = v0 + a s and psi(s) = psi0 + w s (integration by parts):

    x(h) - x0 = [v(s) sin(psi(s)) / w + a cos(psi(s)) / w^2] from 0 to h
    y(h) - y0 = [-v(s) cos(psi(s)) / w + a sin(psi(s)) / w^2] from 0 to h

and, when |w h| is tiny, the second-order series about the mid-step heading.

Bounds (every motion): speed 0 <= v <= ``v_max``; turn rate |w| <= ``turn_rate_max``;
tangential acceleration |a| <= ``a_max``; lateral (centripetal) acceleration |v w| <= ``a_max``
(the turn rate is reduced when the speed would exceed it). Commanded values beyond the bounds
are clipped, not refused.

Motions (Integer parameter ``motion``):

0. **static**: stays at (xt0, yt0) with heading psit0; v = 0.
1. **straight line**: constant speed ``speed`` (clipped to v_max) along psit0, from the start.
2. **circle**: constant speed ``speed`` and constant turn rate ``turn_rate`` (clipped to
   turn_rate_max and to a_max / speed); radius speed / |turn_rate|; turn_rate > 0 turns left.
3. **stop-and-go**: starts at rest; in each cycle it is commanded to ``speed`` for ``t_go``
   seconds, then to 0 for ``t_stop`` seconds; the speed follows the command at +/- a_max
   (trapezoidal profile). It turns at ``turn_rate`` while moving (0: a straight line).
   A target at rest does not turn (every motion).
4. **random manoeuvres**: every manoeuvre interval (uniform in [0.5, 1.5] x
   ``manoeuvre_period``) a new speed command uniform in [0, v_max] and a new turn-rate command
   uniform in [-turn_rate_max, turn_rate_max] are drawn from ``random.Random(seed)``; the speed
   follows its command at +/- a_max, the turn rate is applied at once (within the bounds). The
   same seed gives the same motion. It starts at rest.
5. **Singer turns**: at the constant speed ``speed`` (clipped to v_max), the lateral
   (centripetal) acceleration is the circle's ``speed turn_rate`` plus a first-order
   Gauss-Markov process ``s`` (Singer, 1970: the manoeuvre acceleration of a target), with
   manoeuvre time constant ``tau = singer_tau`` and RMS ``sigma = singer_acc_rms``::

       s' = -s / tau + w,   E[s(t) s(t + d)] = sigma^2 exp(-|d| / tau)

   (w white, of PSD 2 sigma^2 / tau). It is sampled exactly and held over each step ``h``
   (the unicycle step stays exact)::

       s_0 = sigma n_0,   s_k = rho s_{k-1} + sigma sqrt(1 - rho^2) n_k,   rho = exp(-h / tau)

   with ``n_k`` standard normal from ``random.Random(seed)``: the samples are exactly the
   continuous process's at the step times (stationary from the first: variance sigma^2,
   correlation rho^k at lag k h), whatever the step; the path depends on the step (one draw
   per step). The turn rate is the lateral acceleration over the speed, within the bounds
   below (the lateral bound ``min(a_max, speed turn_rate_max)`` clips the process: with
   sigma at a third of it, 0.3 % of the time); a target at rest does not turn.
6. **evasive**: a scripted jinking pattern, the same whatever the UAV does (the target is
   uncooperative and does not see the UAV: its path is the same for every tracker and
   controller that chases it, and no input of the UAV's true state is needed). Jinks follow
   one another, each lasting uniform [0.5, 1.5] x ``jink_period``; each is a hard turn at the
   bound (turn-rate command ``+/- turn_rate_max``, reduced to ``a_max / v`` by the lateral
   bound), the opposite way to the previous one (the first way drawn), with a new speed
   command uniform in [0, v_max], followed at +/- a_max: a zig-zag with sudden speed changes.
   Drawn from ``random.Random(seed)``; it starts at rest.

``t_manoeuvre`` (motions 3 to 6, default 0): before it the target moves on the circle of
motion 2 (``speed``, ``turn_rate``, from the start at ``speed``), from it on it manoeuvres
(stop-and-go cycles, random draws, the Singer process and the jinks start at ``t_manoeuvre``).
With the paper's evaluation (tracking forced at 55 s with the target in view) the same start
as configs/paper.yaml's circle, then the manoeuvres; with 0 motions 3 and 4 are what they were
to the bit.

The target's vertices (used by the Camera FMU) are (+/-s, +/-s, 0) in the target frame,
s = ``half_size`` (``estimators.geometry.TARGET_HALF_SIDE`` by default); the target frame is
rotated by psit about z.
"""

from __future__ import annotations

import math
import random

from estimators.geometry import TARGET_HALF_SIDE

from .model import (
    OUTPUT,
    PARAMETER,
    Model,
    Var,
    outputs,
    require,
    require_non_negative,
    require_positive,
)

STATIC, STRAIGHT, CIRCLE, STOP_AND_GO, RANDOM, SINGER, EVASIVE = range(7)
_MOTIONS = (
    "0 static, 1 straight line, 2 circle, 3 stop-and-go, 4 random manoeuvres, 5 Singer turns, "
    "6 evasive"
)
#: the motions that manoeuvre from ``t_manoeuvre`` on (a circle before it)
MANOEUVRING = (STOP_AND_GO, RANDOM, SINGER, EVASIVE)

VARIABLES = (
    Var("motion", PARAMETER, CIRCLE, f"motion: {_MOTIONS}", type=int),
    Var("xt0", PARAMETER, 8.0, "initial position x", "m"),
    Var("yt0", PARAMETER, 7.0, "initial position y", "m"),
    Var("psit0", PARAMETER, 0.0, "initial heading (from +x towards +y)", "rad"),
    Var("speed", PARAMETER, 1.0, "commanded speed (motions 1, 2, 3)", "m/s"),
    Var("turn_rate", PARAMETER, 1.0 / 6.0, "commanded turn rate (motions 2, 3)", "rad/s"),
    Var("v_max", PARAMETER, 2.0, "speed bound", "m/s"),
    Var("turn_rate_max", PARAMETER, 0.5, "turn-rate bound", "rad/s"),
    Var("a_max", PARAMETER, 1.0, "bound of the tangential and of the lateral acceleration", "m/s2"),
    Var("t_go", PARAMETER, 6.0, "stop-and-go: duration of a go command", "s"),
    Var("t_stop", PARAMETER, 3.0, "stop-and-go: duration of a stop command", "s"),
    Var("manoeuvre_period", PARAMETER, 4.0, "random: mean time between manoeuvres", "s"),
    Var("seed", PARAMETER, 0, "seed of the random manoeuvres (motions 4, 5, 6)", type=int),
    Var("t_manoeuvre", PARAMETER, 0.0,
        "motions 3-6: start of the manoeuvres (a circle of motion 2 before it)", "s"),
    Var("singer_acc_rms", PARAMETER, 0.2,
        "Singer: RMS of the lateral manoeuvre acceleration (Gauss-Markov)", "m/s2"),
    Var("singer_tau", PARAMETER, 3.0, "Singer: manoeuvre time constant (correlation time)", "s"),
    Var("jink_period", PARAMETER, 2.0, "evasive: mean duration of a jink", "s"),
    Var("half_size", PARAMETER, TARGET_HALF_SIDE, "half side of the square target", "m"),
    Var("xt", OUTPUT, 8.0, "target position x (inertial)", "m"),
    Var("yt", OUTPUT, 7.0, "target position y (inertial)", "m"),
    Var("zt", OUTPUT, 0.0, "target position z (on the ground plane)", "m"),
    Var("psit", OUTPUT, 0.0, "target heading (unwrapped)", "rad"),
    *outputs("target velocity (inertial)", "vxt vyt", "m/s"),
    *outputs("target acceleration (inertial)", "axt ayt", "m/s2"),
    Var("vt", OUTPUT, 0.0, "target speed", "m/s"),
    Var("wt", OUTPUT, 0.0, "target turn rate", "rad/s"),
)


def advance(x, y, psi, v, a, w, h):
    """Exact unicycle step: (x, y, psi, v) after ``h`` with ``a`` and ``w`` held constant."""
    v1 = v + a * h
    psi1 = psi + w * h
    if abs(w * h) > 1e-4:
        s0, c0, s1, c1 = math.sin(psi), math.cos(psi), math.sin(psi1), math.cos(psi1)
        dx = (v1 * s1 - v * s0) / w + a * (c1 - c0) / (w * w)
        dy = (-v1 * c1 + v * c0) / w + a * (s1 - s0) / (w * w)
    else:
        # Series about the mid-step heading m: cos(m + e) ~ cos m - e sin m - e^2/2 cos m.
        m = psi + 0.5 * w * h
        cm, sm = math.cos(m), math.sin(m)
        dist = v * h + 0.5 * a * h * h
        # int_0^h (v + a s) e ds with e = w (s - h/2): a w h^3 / 12
        first = a * w * h**3 / 12.0
        # int_0^h (v + a s) e^2 / 2 ds ~ v w^2 h^3 / 24 (+ a-term of order w^2 h^4)
        second = w * w * h**3 * (v / 24.0 + a * h / 48.0)
        dx = dist * cm - first * sm - second * cm
        dy = dist * sm + first * cm - second * sm
    return x + dx, y + dy, psi1, v1


class GroundTargetModel(Model):
    """Ground target on z = 0 with seven motions (see the module docstring), exact steps."""

    description = (
        "Uncooperative ground target (static, line, circle, stop-and-go, random, Singer, evasive)"
    )
    VARIABLES = VARIABLES

    def initialize(self) -> None:
        require(0 <= self.motion <= EVASIVE, "motion", _MOTIONS, self.motion)
        require_positive(self, "v_max", "a_max", "half_size", "manoeuvre_period")
        require_non_negative(self, "turn_rate_max", "speed", "t_stop", "t_manoeuvre")
        require_non_negative(self, "singer_acc_rms")
        require_positive(self, "t_go", "singer_tau", "jink_period")
        for name in ("xt0", "yt0", "psit0", "turn_rate"):
            value = getattr(self, name)
            require(math.isfinite(value), name, "a finite number", value)
        self._rng = random.Random(self.seed)
        self._x, self._y, self._psi = self.xt0, self.yt0, self.psit0
        self._v_cmd = min(self.speed, self.v_max)
        self._w_cmd = max(-self.turn_rate_max, min(self.turn_rate, self.turn_rate_max))
        self._next_manoeuvre = 0.0
        # motions 3-6 circle until t_manoeuvre (when it is > 0)
        prelude = self.motion in MANOEUVRING and self.t_manoeuvre > 0.0
        if self.motion in (STRAIGHT, CIRCLE, SINGER) or prelude:
            self._v = self._v_cmd
        else:
            self._v = 0.0
        if self.motion == STRAIGHT or self.motion == STATIC:
            self._w_cmd = 0.0
        self._w_circle = self._w_cmd  # the circle's turn rate (Singer: the mean turn)
        self._singer = None  # the Singer process s, drawn from t_manoeuvre on
        self._jink_sign = 0.0  # the way of the last jink (evasive), 0 before the first
        if self.motion in (RANDOM, EVASIVE):
            if prelude:
                self._next_manoeuvre = self.t_manoeuvre
            else:
                self._draw_manoeuvre(0.0)
        self._a, self._w = 0.0, self._turn_rate(self._v, self._v)
        self._write_outputs()

    # -- commands ------------------------------------------------------------------------------

    def _draw_manoeuvre(self, t: float) -> None:
        rng = self._rng
        if self.motion == EVASIVE:
            return self._draw_jink(t)
        self._v_cmd = rng.uniform(0.0, self.v_max)
        self._w_cmd = rng.uniform(-self.turn_rate_max, self.turn_rate_max)
        self._next_manoeuvre = t + self.manoeuvre_period * rng.uniform(0.5, 1.5)

    def _draw_jink(self, t: float) -> None:
        """Evasive: a hard turn the other way, a new speed command and the jink's end."""
        rng = self._rng
        if self._jink_sign == 0.0:
            self._jink_sign = 1.0 if rng.random() < 0.5 else -1.0
        else:
            self._jink_sign = -self._jink_sign
        self._v_cmd = rng.uniform(0.0, self.v_max)
        self._w_cmd = self._jink_sign * self.turn_rate_max
        self._next_manoeuvre = t + self.jink_period * rng.uniform(0.5, 1.5)

    def _singer_turn(self, t: float, dt: float, v: float) -> None:
        """Singer: the turn-rate command of this step, ``(v w_circle + s) / v``, with ``s``
        the Gauss-Markov sample held over the step (module docstring)."""
        if t < self.t_manoeuvre - 1e-12:
            return  # the circle
        sigma, gauss = self.singer_acc_rms, self._rng.gauss
        if self._singer is None:  # the stationary distribution: N(0, sigma^2)
            self._singer = sigma * gauss(0.0, 1.0)
        else:
            rho = math.exp(-dt / self.singer_tau)
            self._singer = rho * self._singer + sigma * math.sqrt(1.0 - rho * rho) * gauss(0.0, 1.0)
        if v > 0.0:
            self._w_cmd = self._w_circle + self._singer / v

    def _speed_command(self, t: float) -> float:
        if self.motion == STOP_AND_GO:
            if t < self.t_manoeuvre - 1e-12:
                return self._v_cmd  # the circle until the manoeuvres start
            t -= self.t_manoeuvre
            cycle = self.t_go + self.t_stop
            phase = t - cycle * math.floor(t / cycle + 1e-12)
            return self._v_cmd if phase < self.t_go - 1e-12 else 0.0
        if self.motion == STATIC:
            return 0.0
        return self._v_cmd

    def _turn_rate(self, v0: float, v1: float) -> float:
        """The commanded turn rate within |w| <= turn_rate_max and |v w| <= a_max."""
        v_hi = max(v0, v1)
        if v_hi <= 0.0:
            return 0.0  # no turning on the spot
        bound = min(self.turn_rate_max, self.a_max / v_hi)
        return max(-bound, min(self._w_cmd, bound))

    # -- stepping ------------------------------------------------------------------------------

    def step(self, t: float, dt: float) -> None:
        if self.motion == RANDOM or self.motion == EVASIVE:
            while t >= self._next_manoeuvre - 1e-12:
                self._draw_manoeuvre(self._next_manoeuvre)
        elif self.motion == SINGER:
            self._singer_turn(t, dt, self._v)
        v_cmd = self._speed_command(t)
        v = self._v
        dv = v_cmd - v
        a = 0.0
        h1 = dt  # time with acceleration a, the rest of the step at a = 0
        if abs(dv) > 1e-12:
            a = math.copysign(self.a_max, dv)
            h1 = min(dt, abs(dv) / self.a_max)
        v_end = v + a * h1 if h1 < dt else v + a * dt
        w = self._turn_rate(v, v_end)
        x, y, psi = self._x, self._y, self._psi
        x, y, psi, v = advance(x, y, psi, v, a, w, h1)
        if h1 < dt:
            v = v_cmd  # reached the command exactly
            x, y, psi, v = advance(x, y, psi, v, 0.0, w, dt - h1)
            a = 0.0
        self._x, self._y, self._psi, self._v = x, y, psi, max(0.0, min(v, self.v_max))
        self._a, self._w = a, w
        self._write_outputs()

    def _write_outputs(self) -> None:
        c, s = math.cos(self._psi), math.sin(self._psi)
        v, a, w = self._v, self._a, self._w
        self.xt, self.yt, self.zt, self.psit = self._x, self._y, 0.0, self._psi
        self.vxt, self.vyt = v * c, v * s
        self.axt = a * c - v * w * s
        self.ayt = a * s + v * w * c
        self.vt, self.wt = v, w
