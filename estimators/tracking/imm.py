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
*Estimation with applications to tracking and navigation*, 2001, chapter 11)::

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
then, on the predictions: both models share ``F`` and ``G`` and differ only by ``Q_j``, so
predicting the mixture is mixing the predictions, and the prediction over ``T`` seconds (the
steps since the last measurement) has a closed form. Since the last measurement the tracker
only accumulates what both models share: ``T``, the held inputs' effect ``U`` and the input
noise's covariance ``B``, every step::

    U <- F U + G u,   B <- F B F^T + sigma_u^2 G G^T      (from 0; a_t's row and column stay 0)

and at the measurement each model's posterior ``(x_i, P_i)`` predicted to now is
``x_i(T) = F(T) x_i + U`` and ``M_i = F(T) P_i F(T)^T`` (the integrator chain composes:
``F(h)^n = F(n h)``), the process noise of model ``j`` is ``C_j = q_j Q_c(T) + B`` (the white
jerk integrated over the cycle is exactly ``Q_c(T)``, however it is cut into steps), and the
priors of step 3 are ``x0_j = sum_i w_ij x_i(T)``,
``P0_j = sum_i w_ij (M_i + d_ij d_ij^T) + C_j`` (``d_ij = x_i(T) - x0_j``): exactly the
step-by-step prediction of each model from its mixed initial condition, for any cycle length.
Between measurements the estimate is ``F(T) x + U`` (``x`` = ``sum_i mu_i x_i`` of the last
measurement: the mixture of the predicted means, whatever the cycle's length turns out to be),
which costs less per step than one Kalman filter's prediction.

Two scalar measurements of one frame (the vision's ``e`` and ``e'``) are one cycle: the
mixing before the first, each model updated by both in turn, ``mu`` multiplied by both
likelihoods (for independent noises the joint update and likelihood).

``tests/test_imm.py`` checks it against filterpy's ``IMMEstimator`` on the same data, and that
it adapts: a lower error than the single filter on a manoeuvring target, none higher on a
constant-velocity one.
"""

from __future__ import annotations

import math

from .target_motion import process_noise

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
        The estimate ``sum_j mu_j x_j``, predicted to now.
    mu : list of float
        The model probabilities after the last measurement.
    """

    def __init__(self, jerk_psd, sigma_u: float, sojourn):
        if len(jerk_psd) != 2 or len(sojourn) != 2:
            raise ValueError(f"jerk_psd = {jerk_psd}, sojourn = {sojourn}: expected two each")
        if not all(t > 0.0 for t in sojourn):
            raise ValueError(f"sojourn = {sojourn}: expected times > 0")
        self.q = (float(jerk_psd[0]), float(jerk_psd[1]))
        self.sigma_u = sigma_u
        self.sojourn = (float(sojourn[0]), float(sojourn[1]))
        self.reset((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))

    def reset(self, x, std) -> None:
        """Every model at the state ``x`` with independent standard deviations ``std``; the
        model probabilities the chain's stationary ones."""
        x = [float(v) for v in x][:3]
        s0, s1, s2 = (float(s) ** 2 for s in std)
        self._xs = [list(x), list(x)]  # each model's posterior at the last measurement
        self._Ps = [(s0, 0.0, 0.0, s1, 0.0, s2)] * 2  # ... and its covariance
        total = self.sojourn[0] + self.sojourn[1]
        self.mu = [self.sojourn[0] / total, self.sojourn[1] / total]  # the chain's stationary
        self._x0 = list(x)  # sum_i mu_i x_i at the last measurement
        self.x = list(x)
        self._since()
        self._open = False  # a cycle's measurements are being applied

    def _since(self) -> None:
        """Since the last measurement: nothing (T, U and B of the module docstring at 0)."""
        self._T = 0.0
        self._U0 = self._U1 = 0.0
        self._b00 = self._b01 = self._b11 = 0.0

    def predict(self, u: float, h: float) -> None:
        """``h`` seconds more with the input ``u`` held: ``T``, ``U``, ``B`` and the estimate
        ``F(T) x + U`` (the first prediction after measurements closes their cycle)."""
        if self._open:
            self._open = False
            self._since()
        hh = h * h
        var = self.sigma_u * self.sigma_u
        self._U0 += h * self._U1 + 0.5 * hh * u  # U <- F U + G u (U2 = 0)
        self._U1 += h * u
        b01, b11 = self._b01, self._b11  # B <- F B F^T + sigma_u^2 G G^T
        self._b00 += 2.0 * h * b01 + hh * b11 + 0.25 * var * hh * hh
        self._b01 = b01 + h * b11 + 0.5 * var * hh * h
        self._b11 = b11 + var * hh
        self._T += h
        T, (x0, x1, x2) = self._T, self._x0
        self.x = [x0 + T * x1 + 0.5 * T * T * x2 + self._U0, x1 + T * x2 + self._U1, x2]

    def _priors(self):
        """Steps 1-3 of the module docstring for the cycle so far: ``(c, x0, P0)``."""
        T = self._T
        T2 = 0.5 * T * T
        zero = (0.0,) * 6
        xs, Ms = [], []
        for x, P in zip(self._xs, self._Ps):  # each posterior predicted over T, without Q
            xs.append([x[0] + T * x[1] + T2 * x[2] + self._U0, x[1] + T * x[2] + self._U1, x[2]])
            Ms.append(_propagate(P, T, T2, zero))
        p = switching(T, self.sojourn)
        mu = self.mu
        c = [p[0][j] * mu[0] + p[1][j] * mu[1] for j in (0, 1)]
        x0s, P0s = [], []
        Qc = process_noise(3, T, 1.0, 0.0) if T > 0.0 else [[0.0] * 3] * 3  # Q_c(T)
        for j in (0, 1):
            q = self.q[j]  # P0 starts as C_j = q_j Q_c(T) + B
            P0 = [q * Qc[0][0] + self._b00, q * Qc[0][1] + self._b01, q * Qc[0][2],
                  q * Qc[1][1] + self._b11, q * Qc[1][2], q * Qc[2][2]]  # fmt: skip
            w = [p[i][j] * mu[i] / c[j] for i in (0, 1)]
            x0 = [w[0] * xs[0][k] + w[1] * xs[1][k] for k in range(3)]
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
            gain = (column[0] / s, column[1] / s, column[2] / s)  # K = P H^T / S
            self._xs[j] = [x[0] + gain[0] * nu, x[1] + gain[1] * nu, x[2] + gain[2] * nu]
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
        xs = self._xs
        self._x0 = [self.mu[0] * xs[0][k] + self.mu[1] * xs[1][k] for k in range(3)]
        self.x = list(self._x0)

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
