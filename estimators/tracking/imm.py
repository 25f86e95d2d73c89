"""A manoeuvre-adaptive tracker: the interacting multiple model (IMM) estimator of two
kinematic filters, in plain floats (it runs at 1 kHz in the guidance).

One horizontal axis of the GPS-free tracking, the state ``x = (e, e', a_t)`` of
:mod:`estimators.tracking.target_motion` (``e'' = a_t - a_uav``, the UAV's measured
acceleration the known input ``u = -a_uav``), under two models that differ only in how fast the
target's acceleration may change (a random walk, white jerk of PSD ``q_j``):

* model 1, *quiet*: a small ``q_1`` (nearly constant acceleration: a straight walk, a steady
  turn; the a_t estimate is smooth);
* model 2, *manoeuvre*: a large ``q_2`` (a start, a stop, a jink: a_t follows a jump within a
  few frames).

The model in effect is a two-state Markov chain in continuous time, leaving model 1 at the
rate ``1 / T_1`` and model 2 at ``1 / T_2`` (``T_j`` the mean sojourn times), so that over a
measurement cycle of ``dt`` seconds (Blom and Bar-Shalom, 1988; Bar-Shalom, Li, Kirubarajan,
*Estimation with applications to tracking and navigation*, 2001, section 11.6)::

    a = 1 / T_1,  b = 1 / T_2,  E = exp(-(a + b) dt)
    p_11 = (b + a E) / (a + b),  p_12 = 1 - p_11,  p_22 = (a + b E) / (a + b),  p_21 = 1 - p_22

One IMM cycle per measurement (a new visual estimate; between frames, and during a short loss,
the models only predict, at every step ``h`` with the input held):

1. predicted model probabilities ``c_j = sum_i p_ij mu_i``, mixing weights
   ``w_ij = p_ij mu_i / c_j``;
2. mixed initial conditions ``x0_j = sum_i w_ij x_i``,
   ``P0_j = sum_i w_ij (P_i + (x_i - x0_j)(x_i - x0_j)^T)``;
3. each model predicted over the cycle from its mixed initial condition (``F``, ``G``, ``Q_j``
   of target_motion's module docstring, step by step);
4. each model updated with the measurement ``z = x_k + v``, ``v ~ N(0, r)``: innovation
   ``nu_j = z - x_j,k``, ``S_j = P_j,kk + r``, the Kalman update, and the likelihood
   ``L_j = N(nu_j; 0, S_j)``;
5. ``mu_j = c_j L_j / sum_i c_i L_i``; the estimate ``x = sum_j mu_j x_j`` (covariance
   ``sum_j mu_j (P_j + (x_j - x)(x_j - x)^T)``).

The cycle's length is known only when the measurement comes, so the mixing (step 2) is done
then, on the predictions: since both models share ``F`` and ``G`` and differ only by ``Q_j``,
predicting the mixture is mixing the predictions. Each model keeps its posterior mean
propagated (``F x_i + G u``, every step) and its posterior covariance propagated without
process noise (``M_i <- F M_i F^T``), and each the process noise accumulated since its last
update (``C_j <- F C_j F^T + Q_j``, from 0); at the measurement ``x0_j``, ``P0_j`` of step 2
predicted to now are ``sum_i w_ij x_i`` and ``sum_i w_ij (M_i + d_ij d_ij^T) + C_j``
(``d_ij = x_i - x0_j``, all propagated): exactly step 3's priors, for any cycle length. Between
measurements the estimate is ``sum_i mu_i x_i`` (the mixture of the propagated means,
whatever the cycle's length turns out to be).

Two scalar measurements of one frame (the vision's ``e`` and ``e'``) are one cycle: the
mixing before the first, each model updated by both in turn, ``mu`` multiplied by both
likelihoods (for independent noises the joint update and likelihood).

``tests/test_imm.py`` checks it against filterpy's ``IMMEstimator`` on the same data, and that
it adapts: a lower error than the single filter on a manoeuvring target, none higher on a
constant-velocity one.
"""

from __future__ import annotations

import math

from .target_motion import input_gain, process_noise

#: index of P[i][j] in the six unique entries (p00, p01, p02, p11, p12, p22)
_AT = ((0, 1, 2), (1, 3, 4), (2, 4, 5))
_LOG_2PI = math.log(2.0 * math.pi)


def _propagate(P, h: float, h2: float, Q):
    """``F P F^T + Q`` of the integrator chain, on the six unique entries (as
    ``KinematicFilter.predict`` writes it out)."""
    p00, p01, p02, p11, p12, p22 = P
    r00 = p00 + h * p01 + h2 * p02
    r01 = p01 + h * p11 + h2 * p12
    r02 = p02 + h * p12 + h2 * p22
    r11, r12 = p11 + h * p12, p12 + h * p22
    return (
        r00 + h * r01 + h2 * r02 + Q[0],
        r01 + h * r02 + Q[1],
        r02 + Q[2],
        r11 + h * r12 + Q[3],
        r12 + Q[4],
        p22 + Q[5],
    )


def switching(dt: float, sojourn: tuple[float, float]) -> tuple[tuple[float, float], ...]:
    """The transition probabilities ``p_ij`` of the two-state chain over ``dt`` (module
    docstring), ``sojourn`` = (T_1, T_2) in seconds."""
    a, b = 1.0 / sojourn[0], 1.0 / sojourn[1]
    decay = math.exp(-(a + b) * dt)
    p11 = (b + a * decay) / (a + b)
    p22 = (a + b * decay) / (a + b)
    return ((p11, 1.0 - p11), (1.0 - p22, p22))


class ManoeuvreIMM:
    """One axis: the IMM of the module docstring, with :class:`KinematicFilter`'s interface
    (``reset``, ``predict``, ``update``, ``x``) for the order-3 state ``(e, e', a_t)``.

    Parameters
    ----------
    jerk_psd : (float, float)
        ``(q_1, q_2)``: the PSD of the target acceleration's random walk in the quiet and in
        the manoeuvre model, m^2/s^5.
    sigma_u : float
        Standard deviation of the known input (the accelerometer's noise, per step), m/s^2.
    sojourn : (float, float)
        ``(T_1, T_2)``: the mean time in each model, s.

    Attributes
    ----------
    x : list of float
        The estimate ``sum_j mu_j x_j``.
    mu : list of float
        The model probabilities after the last measurement.
    """

    def __init__(self, jerk_psd, sigma_u: float, sojourn):
        if len(jerk_psd) != 2 or len(sojourn) != 2:
            raise ValueError(f"jerk_psd = {jerk_psd}, sojourn = {sojourn}: expected two each")
        if not all(t > 0.0 for t in sojourn):
            raise ValueError(f"sojourn = {sojourn}: expected times > 0")
        self.q = tuple(float(q) for q in jerk_psd)
        self.sigma_u = sigma_u
        self.sojourn = (float(sojourn[0]), float(sojourn[1]))
        total = self.sojourn[0] + self.sojourn[1]
        self.mu = [self.sojourn[0] / total, self.sojourn[1] / total]  # the chain's stationary
        self.x = [0.0, 0.0, 0.0]
        self._xs = [[0.0] * 3, [0.0] * 3]  # each model's mean (propagated posterior)
        self._Ps = [(0.0,) * 6, (0.0,) * 6]  # posterior (in a cycle) or M_i (between)
        self._Cs = [(0.0,) * 6, (0.0,) * 6]  # process noise accumulated since the update
        self._elapsed = 0.0  # since the last measurement
        self._open = False  # a cycle's measurements are being applied
        self._h = math.nan
        self._Q: list = []
        self._G: list[float] = []

    def reset(self, x, std) -> None:
        """Every model at the state ``x`` with independent standard deviations ``std``; the
        model probabilities the chain's stationary ones."""
        x = [float(v) for v in x][:3]
        s0, s1, s2 = (float(s) ** 2 for s in std)
        self._xs = [list(x), list(x)]
        self._Ps = [(s0, 0.0, 0.0, s1, 0.0, s2)] * 2
        self._Cs = [(0.0,) * 6] * 2
        total = self.sojourn[0] + self.sojourn[1]
        self.mu = [self.sojourn[0] / total, self.sojourn[1] / total]
        self.x = list(x)
        self._elapsed, self._open = 0.0, False

    def predict(self, u: float, h: float) -> None:
        """Every model's mean ``F x_i + G u``, ``M_i <- F M_i F^T``, ``C_i <- F C_i F^T + Q_i``
        over ``h`` seconds (the first prediction after measurements closes their cycle)."""
        if h != self._h:  # G and each Q for this step (the step is constant: once)
            self._h = h
            self._G = input_gain(3, h)
            self._Q = []
            for q in self.q:
                Q = process_noise(3, h, q, self.sigma_u)
                self._Q.append((Q[0][0], Q[0][1], Q[0][2], Q[1][1], Q[1][2], Q[2][2]))
        if self._open:  # the posteriors become the M_i of the next cycle
            self._open = False
            self._Cs = [(0.0,) * 6] * 2
            self._elapsed = 0.0
        h2 = 0.5 * h * h
        g0, g1 = self._G[0] * u, self._G[1] * u
        zero = (0.0,) * 6
        for j in (0, 1):
            x0, x1, x2 = self._xs[j]
            self._xs[j] = [x0 + h * x1 + h2 * x2 + g0, x1 + h * x2 + g1, x2]
            self._Ps[j] = _propagate(self._Ps[j], h, h2, zero)
            self._Cs[j] = _propagate(self._Cs[j], h, h2, self._Q[j])
        self._elapsed += h
        self._combine(self.mu)

    def _priors(self):
        """Steps 1-3 of the module docstring for the cycle so far: ``(c, x0, P0)``."""
        p = switching(self._elapsed, self.sojourn)
        mu, xs, Ms = self.mu, self._xs, self._Ps
        c = [p[0][j] * mu[0] + p[1][j] * mu[1] for j in (0, 1)]
        x0s, P0s = [], []
        for j in (0, 1):
            w = [p[i][j] * mu[i] / c[j] for i in (0, 1)]
            x0 = [w[0] * xs[0][k] + w[1] * xs[1][k] for k in range(3)]
            P0 = list(self._Cs[j])
            for i in (0, 1):
                d = [xs[i][k] - x0[k] for k in range(3)]
                M = Ms[i]
                for a in range(3):
                    for b in range(a, 3):
                        P0[_AT[a][b]] += w[i] * (M[_AT[a][b]] + d[a] * d[b])
            x0s.append(x0)
            P0s.append(tuple(P0))
        return c, x0s, P0s

    def update(self, i: int, z: float, r: float) -> None:
        """The scalar measurement ``z = x_i + v``, ``v ~ N(0, r)`` (steps 4-5; the mixing of
        steps 1-3 before the first measurement of a cycle)."""
        if not self._open:
            self.mu, self._xs, self._Ps = self._priors()
            self._open = True
        logs = []
        for j in (0, 1):
            P, x = self._Ps[j], self._xs[j]
            column = [P[_AT[k][i]] for k in range(3)]  # P[:, i]
            s = column[i] + r  # S = H P H^T + R
            nu = z - x[i]  # innovation
            k0, k1, k2 = column[0] / s, column[1] / s, column[2] / s  # K = P H^T / S
            self._xs[j] = [x[0] + k0 * nu, x[1] + k1 * nu, x[2] + k2 * nu]
            gain = (k0, k1, k2)
            # P <- P - K P[i, :], on the unique entries
            self._Ps[j] = tuple(
                P[_AT[a][b]] - gain[a] * column[b] for a, b in ((0, 0), (0, 1), (0, 2),
                                                                (1, 1), (1, 2), (2, 2))
            )  # fmt: skip
            logs.append(-0.5 * (nu * nu / s + math.log(s) + _LOG_2PI))  # log N(nu; 0, S)
        top = max(logs)  # likelihoods relative to the larger: no underflow after a long loss
        weights = [self.mu[j] * math.exp(logs[j] - top) for j in (0, 1)]
        total = weights[0] + weights[1]
        self.mu = [weights[0] / total, weights[1] / total]
        self._combine(self.mu)

    def _combine(self, mu) -> None:
        xs = self._xs
        self.x = [mu[0] * xs[0][k] + mu[1] * xs[1][k] for k in range(3)]

    def covariance(self) -> list[list[float]]:
        """The covariance of :attr:`x`: of the mixture of the posteriors after a measurement,
        of the predicted mixture between measurements (not needed by the tracking: tests)."""
        if self._open:
            mu, xs, Ps = self.mu, self._xs, self._Ps
        else:
            mu, xs, Ps = self._priors()
        x = [mu[0] * xs[0][k] + mu[1] * xs[1][k] for k in range(3)]
        out = [[0.0] * 3 for _ in range(3)]
        for j in (0, 1):
            d = [xs[j][k] - x[k] for k in range(3)]
            for a in range(3):
                for b in range(3):
                    out[a][b] += mu[j] * (Ps[j][_AT[a][b]] + d[a] * d[b])
        return out
