"""Optic flow of the virtual image features from consecutive frames (section 5.3).

The velocity errors of eq (48) need the image-feature rates ``v p' = (vu_i', vn_i')``. The
camera gives positions only, once per frame, so the rates come from consecutive frames:

* :func:`finite_difference_flow`: ``p' ~ (p_k - p_{k-1}) / dt``. This is the rate at the
  midpoint ``t_k - dt/2`` to second order, so it is returned with the midpoint features
  ``(p_k + p_{k-1}) / 2``, which the image Jacobian must then be evaluated at.
* :class:`FeatureFlowKalman`: one constant-velocity Kalman filter per feature coordinate
  (filterpy), state ``(p, p')`` per coordinate, white-noise acceleration of standard deviation
  ``accel_noise`` and measurement noise ``meas_noise``. Its estimates refer to the current
  frame ``t_k``.

Units: pixels and pixels per second (any consistent units work).
"""

from __future__ import annotations

import numpy as np


def finite_difference_flow(p_prev, p_cur, dt: float):
    """Finite-difference flow between two frames.

    ``p' = (p_k - p_{k-1}) / dt`` (second-order accurate at the midpoint), returned with the
    midpoint features ``p_mid = (p_k + p_{k-1}) / 2``.

    Parameters
    ----------
    p_prev, p_cur : array_like, shape (m,)
        Feature coordinates of the previous and the current frame.
    dt : float
        Time between the two frames, > 0.

    Returns
    -------
    p_mid, p_dot : ndarray, shape (m,)
    """
    if not dt > 0.0:
        raise ValueError(f"dt = {dt}: expected > 0")
    p_prev = np.asarray(p_prev, dtype=float)
    p_cur = np.asarray(p_cur, dtype=float)
    return 0.5 * (p_prev + p_cur), (p_cur - p_prev) / dt


class FeatureFlowKalman:
    """Constant-velocity Kalman filter for ``m`` independent feature coordinates (filterpy).

    State (ordered by coordinate): ``x = (p_1, p_1', p_2, p_2', ..., p_m, p_m')``.

    Model per coordinate, over a frame interval ``dt``::

        x_k = F x_{k-1} + w,   F = [[1, dt], [0, 1]],
        Q   = accel_noise^2 [[dt^4/4, dt^3/2], [dt^3/2, dt^2]]   (piecewise white acceleration)
        z_k = H x_k + v,       H = [1, 0],  R = meas_noise^2

    ``reset(p)`` starts the filter at the measured positions with zero rate and rate standard
    deviation ``init_vel_std``; the first ``update`` after it then gives about the
    finite-difference rate, later ones smooth it.

    Parameters
    ----------
    m : int
        Number of scalar coordinates (8 for four features ``(vu, vn)``).
    meas_noise : float
        Measurement noise standard deviation [px], > 0.
    accel_noise : float
        Process noise: standard deviation of the feature acceleration [px/s^2], >= 0.
    init_vel_std : float
        Initial rate standard deviation [px/s], > 0.
    """

    def __init__(self, m: int, meas_noise: float, accel_noise: float, init_vel_std: float):
        if m < 1:
            raise ValueError(f"m = {m}: expected >= 1")
        if not meas_noise > 0.0:
            raise ValueError(f"meas_noise = {meas_noise}: expected > 0")
        if not accel_noise >= 0.0:
            raise ValueError(f"accel_noise = {accel_noise}: expected >= 0")
        if not init_vel_std > 0.0:
            raise ValueError(f"init_vel_std = {init_vel_std}: expected > 0")
        self.m = m
        self.meas_noise = float(meas_noise)
        self.accel_noise = float(accel_noise)
        self.init_vel_std = float(init_vel_std)
        # filterpy is imported here, not at module level: it costs ~0.7 s (it pulls in scipy
        # and matplotlib), which the finite-difference option does not need to pay.
        from filterpy.kalman import KalmanFilter

        kf = KalmanFilter(dim_x=2 * m, dim_z=m)
        kf.H = np.zeros((m, 2 * m))
        kf.H[np.arange(m), 2 * np.arange(m)] = 1.0  # z = H x: positions only
        kf.R = np.eye(m) * self.meas_noise**2
        self.kf = kf
        self.initialized = False
        self._cache: dict[float, tuple] = {}  # frame interval -> (F, Q), see _matrices

    def reset(self, p) -> None:
        """Start at positions ``p`` (shape (m,)) with zero rate."""
        p = np.asarray(p, dtype=float)
        x = np.zeros(2 * self.m)
        x[0::2] = p
        self.kf.x = x
        diag = np.empty(2 * self.m)
        diag[0::2] = self.meas_noise**2
        diag[1::2] = self.init_vel_std**2
        self.kf.P = np.diag(diag)
        self.initialized = True

    def _matrices(self, dt: float):
        """``(F, Q)`` for the frame interval ``dt``, computed once per distinct interval (a
        camera at a fixed frame rate gives a few dozen: rebuilding them with ``np.kron`` and
        ``Q_discrete_white_noise`` every frame cost 85 % of the filter's time). The cached
        arrays are the ones computed, so the results are bit-identical."""
        cached = self._cache.get(dt)
        if cached is None:
            if len(self._cache) >= 256:  # a camera with jittering intervals: stay bounded
                self._cache.clear()
            cached = self._cache[dt] = self._compute_matrices(dt)
        return cached

    def _compute_matrices(self, dt: float):
        block = np.array([[1.0, dt], [0.0, 1.0]])
        F = np.kron(np.eye(self.m), block)
        if self.accel_noise > 0.0:
            from filterpy.common import Q_discrete_white_noise

            Q = Q_discrete_white_noise(2, dt=dt, var=self.accel_noise**2, block_size=self.m)
        else:
            Q = np.zeros((2 * self.m, 2 * self.m))
        return F, Q

    def update(self, p, dt: float):
        """Predict over ``dt`` (> 0) and correct with the measured positions ``p``.

        Returns the filtered positions and rates at the current frame, each shape (m,).
        If the filter was not initialized, it is reset at ``p`` (rates zero).
        """
        p = np.asarray(p, dtype=float)
        if not self.initialized:
            self.reset(p)
            return p.copy(), np.zeros(self.m)
        if not dt > 0.0:
            raise ValueError(f"dt = {dt}: expected > 0")
        F, Q = self._matrices(dt)
        self.kf.predict(F=F, Q=Q)  # x = F x ; P = F P F' + Q
        self.kf.update(p)  # K = P H' (H P H' + R)^-1 ; x = x + K (z - H x)
        x = self.kf.x.reshape(-1)
        return x[0::2].copy(), x[1::2].copy()
