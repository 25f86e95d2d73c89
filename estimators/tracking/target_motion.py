"""Kinematic Kalman filters of the tracking phase, in plain floats (they run at 1 kHz).

:class:`KinematicFilter` is one axis of a chain of integrators driven by a known input:

* ``order=3``, the target relative to the UAV along one horizontal inertial axis, state
  ``x = (e, e', a_t)``: the relative position ``e`` (target minus UAV, eq 12), its rate and the
  target's acceleration ``a_t``, with the UAV's own measured acceleration as the known input
  ``u = -a_uav``::

      e'' = a_t - a_uav,        a_t' = w   (random walk, white jerk of PSD ``q``)

* ``order=2``, the UAV's altitude, state ``x = (z, z')``, the input ``u = a_uav_z`` (the
  accelerometer's, gravity removed) and white acceleration of PSD ``q`` besides the input's
  own noise: ``z'' = u + w``.

Discretized over a step ``h`` with the input held (zero-order hold)::

    x_k = F x_{k-1} + G u + w_k,    F_ij = h^(j-i) / (j-i)!  (j >= i, else 0)
    G   = F[:, n-1] without the last row's 1, i.e. (h^2/2, h) for the first two states
          (and 0 for a_t): the input acts on the acceleration
    Q   = q Q_c + sigma_u^2 G G^T,  Q_c,ij = h^(2n-1-i-j) / ((2n-1-i-j) (n-1-i)! (n-1-j)!)

(``Q_c`` the exact covariance of the integrated white noise on the last state, e.g. for
``order=3`` the white-jerk matrix ``[[h^5/20, h^4/8, h^3/6], [h^4/8, h^3/3, h^2/2], [h^3/6,
h^2/2, h]]``; ``sigma_u`` the standard deviation of the input, the accelerometer's noise, a
new draw every step). Between measurements the filter only predicts; that is also the dead
reckoning of a short loss of the target.

Measurements are scalar, ``z = x_i + v``, ``v ~ N(0, r)`` (the vision's ``e`` and ``e'``, the
altimeter's ``z``), applied one after the other, which for independent measurement noises is
the joint update (the standard equations with ``H = e_i^T``)::

    S = P_ii + r,   K = P[:, i] / S,   x <- x + K (z - x_i),   P <- P - K P[i, :]

``tests/test_target_motion.py`` checks the filter against filterpy's ``KalmanFilter`` on the
same data and against the steady state of the discrete Riccati equation.
"""

from __future__ import annotations

import math


def process_noise(order: int, h: float, q: float, sigma_u: float) -> list[list[float]]:
    """``Q = q Q_c + sigma_u^2 G G^T`` of the module docstring (a list of rows)."""
    n = order
    g = input_gain(order, h)
    rows = []
    for i in range(n):
        row = []
        for j in range(n):
            k = 2 * n - 1 - i - j
            qc = h**k / (k * math.factorial(n - 1 - i) * math.factorial(n - 1 - j))
            row.append(q * qc + sigma_u * sigma_u * g[i] * g[j])
        rows.append(row)
    return rows


def input_gain(order: int, h: float) -> list[float]:
    """``G``: the held input's effect on (position, rate[, a_t]) over ``h``."""
    return [0.5 * h * h, h, 0.0][:order]


class KinematicFilter:
    """One axis: the Kalman filter of the module docstring.

    Parameters
    ----------
    order : int
        3: (e, e', a_t) with the input on the acceleration; 2: (z, z').
    q : float
        PSD of the white noise on the last state (jerk for order 3, m^2/s^5; acceleration
        for order 2, m^2/s^3).
    sigma_u : float
        Standard deviation of the known input (the accelerometer's noise), m/s^2.

    Attributes
    ----------
    x : list of float
        The state estimate.
    P : list of list of float
        Its covariance.
    """

    def __init__(self, order: int, q: float, sigma_u: float):
        if order not in (2, 3):
            raise ValueError(f"order = {order}: expected 2 or 3")
        self.order = order
        self.q = q
        self.sigma_u = sigma_u
        self.x = [0.0] * order
        self.P = [[0.0] * order for _ in range(order)]
        self._h = math.nan
        self._Q: list[list[float]] = []
        self._G: list[float] = []

    def reset(self, x, std) -> None:
        """Start at the state ``x`` with independent standard deviations ``std``."""
        n = self.order
        self.x = [float(v) for v in x][:n]
        self.P = [[float(std[i]) ** 2 if i == j else 0.0 for j in range(n)] for i in range(n)]

    def predict(self, u: float, h: float) -> None:
        """``x <- F x + G u``, ``P <- F P F^T + Q`` over ``h`` seconds.

        Written out for the two orders (``F`` is the integrator chain, ``P`` symmetric): the
        filters run every 1 ms step, where the generic matrix products cost 30-40 us each."""
        if h != self._h:  # G, Q for this step (the step is constant: computed once)
            self._h = h
            self._G = input_gain(self.order, h)
            self._Q = process_noise(self.order, h, self.q, self.sigma_u)
        G, Q, P, x = self._G, self._Q, self.P, self.x
        if self.order == 2:
            (p00, p01), (_, p11) = P
            a = p01 + h * p11  # (F P)_01; (F P)_00 = p00 + h p01
            self.x = [x[0] + h * x[1] + G[0] * u, x[1] + G[1] * u]
            p01n = a + Q[0][1]
            self.P = [
                [p00 + h * p01 + h * a + Q[0][0], p01n],
                [p01n, p11 + Q[1][1]],
            ]
            return
        h2 = 0.5 * h * h
        (p00, p01, p02), (_, p11, p12), (_, _, p22) = P
        # F P, row by row: row0 = P0 + h P1 + h2 P2, row1 = P1 + h P2, row2 = P2
        r00 = p00 + h * p01 + h2 * p02
        r01 = p01 + h * p11 + h2 * p12
        r02 = p02 + h * p12 + h2 * p22
        r11, r12 = p11 + h * p12, p12 + h * p22
        # (F P) F^T: column j of F^T is row j of F
        n00 = r00 + h * r01 + h2 * r02 + Q[0][0]
        n01 = r01 + h * r02 + Q[0][1]
        n02 = r02 + Q[0][2]
        n11 = r11 + h * r12 + Q[1][1]
        n12 = r12 + Q[1][2]
        n22 = p22 + Q[2][2]
        self.x = [x[0] + h * x[1] + h2 * x[2] + G[0] * u, x[1] + h * x[2] + G[1] * u, x[2]]
        self.P = [[n00, n01, n02], [n01, n11, n12], [n02, n12, n22]]

    def update(self, i: int, z: float, r: float) -> None:
        """The scalar measurement ``z = x_i + v``, ``v ~ N(0, r)``.

        Written out for the two orders, as the standard equations of the module docstring
        with ``K_j = P_ji / S`` (the altitude filter updates every 1 ms step)."""
        P, x = self.P, self.x
        s = P[i][i] + r
        innovation = z - x[i]
        if self.order == 2:
            k0, k1 = P[0][i] / s, P[1][i] / s
            r0, r1 = P[i]
            self.x = [x[0] + k0 * innovation, x[1] + k1 * innovation]
            self.P = [
                [P[0][0] - k0 * r0, P[0][1] - k0 * r1],
                [P[1][0] - k1 * r0, P[1][1] - k1 * r1],
            ]
            return
        k0, k1, k2 = P[0][i] / s, P[1][i] / s, P[2][i] / s
        r0, r1, r2 = P[i]
        self.x = [x[0] + k0 * innovation, x[1] + k1 * innovation, x[2] + k2 * innovation]
        self.P = [
            [P[0][0] - k0 * r0, P[0][1] - k0 * r1, P[0][2] - k0 * r2],
            [P[1][0] - k1 * r0, P[1][1] - k1 * r1, P[1][2] - k1 * r2],
            [P[2][0] - k2 * r0, P[2][1] - k2 * r1, P[2][2] - k2 * r2],
        ]
