"""The kinematic Kalman filters of the tracking phase (estimators/tracking/target_motion.py)
against a second implementation (filterpy's KalmanFilter on the continuous system discretized
by matrix exponentials, not on the filter's own matrices) and analytic cases (the steady state
of the discrete Riccati equation, a constant target acceleration)."""

import random

import numpy as np
import pytest
from filterpy.kalman import KalmanFilter
from scipy.linalg import solve_discrete_are

from estimators.tracking.target_motion import KinematicFilter
from tests.helpers.references import van_loan


def _filterpy(order, h, q, sigma_u, x0, std, r):
    """filterpy's filter on the continuous system discretized by matrix exponentials (Van
    Loan's method, tests/helpers/references.py): F, B and Q are not the project's."""
    kf = KalmanFilter(dim_x=order, dim_z=1, dim_u=1)
    F, G, Q = van_loan(order, h, q, sigma_u)
    kf.F = F
    kf.B = G.reshape(order, 1)
    kf.Q = Q
    kf.H = np.zeros((1, order))
    kf.H[0, 0] = 1.0
    kf.R = np.array([[r]])
    kf.x = np.array(x0, dtype=float).reshape(order, 1)
    kf.P = np.diag(np.square(std))
    return kf


@pytest.mark.parametrize("order", [2, 3])
def test_the_filter_is_filterpys_kalman_filter_on_the_same_data(order):
    """1 kHz prediction with a random input, a position measurement every 33 steps: the
    hand-written filter and filterpy's agree to rounding (state and covariance)."""
    h, q, sigma_u, r = 1e-3, 0.05, 0.05, 0.01**2
    x0, std = [0.5, -0.2, 0.1][:order], [0.01, 1.0, 0.3][:order]
    ours = KinematicFilter(order, q, sigma_u)
    ours.reset(x0, std)
    ref = _filterpy(order, h, q, sigma_u, x0, std, r)
    rng = random.Random(1)
    for k in range(3000):
        u = rng.gauss(0.0, 1.0)
        ours.predict(u, h)
        ref.predict(u=np.array([[u]]))
        if k % 33 == 0:
            z = rng.gauss(0.0, 0.5)
            ours.update(0, z, r)
            ref.update(np.array([[z]]))
    assert np.allclose(ours.x, ref.x.ravel(), rtol=1e-9, atol=1e-12)
    assert np.allclose(ours.P, ref.P, rtol=1e-7, atol=1e-15)


def test_two_scalar_updates_are_the_joint_update_of_position_and_rate():
    """Sequential updates of e and e' (independent noises) = filterpy's 2-D measurement."""
    ours = KinematicFilter(3, 0.05, 0.05)
    ours.reset([0.3, 0.1, 0.0], [0.1, 0.5, 0.3])
    ours.predict(0.2, 0.033)
    ref = _filterpy(3, 0.033, 0.05, 0.05, [0.3, 0.1, 0.0], [0.1, 0.5, 0.3], 0.0)
    ref.predict(u=np.array([[0.2]]))
    ours.update(0, 0.25, 1e-4)
    ours.update(1, 0.05, 0.01)
    ref.update(np.array([[0.25], [0.05]]), R=np.diag([1e-4, 0.01]), H=np.eye(3)[:2])
    assert np.allclose(ours.x, ref.x.ravel(), rtol=1e-10, atol=1e-14)
    assert np.allclose(ours.P, ref.P, rtol=1e-9, atol=1e-15)


def test_the_covariance_converges_to_the_discrete_riccati_solution():
    """Predict and update every step: the prior covariance tends to the DARE's solution."""
    h, q, sigma_u, r = 0.033, 0.05, 0.05, 0.01**2
    kf = KinematicFilter(3, q, sigma_u)
    kf.reset([0.0, 0.0, 0.0], [1.0, 1.0, 1.0])
    for _ in range(2000):
        kf.predict(0.0, h)
        prior = np.array(kf.P)
        kf.update(0, 0.0, r)
    F, _G, Q = van_loan(3, h, q, sigma_u)  # the continuous system by expm, not the filter's
    H = np.array([[1.0, 0.0, 0.0]])
    expected = solve_discrete_are(F.T, H.T, Q, [[r]])
    assert np.allclose(prior, expected, rtol=1e-6)


def test_a_constant_target_acceleration_is_estimated_from_positions_and_the_known_input():
    """Target at a_t = 0.24 m/s^2, the UAV accelerating at 0.5 sin(t): noise-free positions
    at 30 Hz; the estimate of a_t converges to 0.24 (and e, e' to the truth)."""
    h, a_t = 1e-3, 0.24
    kf = KinematicFilter(3, 0.05, 0.05)
    e, de = 1.0, 0.5
    kf.reset([e, de, 0.0], [0.01, 1.0, 0.3])
    for k in range(20000):
        a_uav = 0.5 * np.sin(k * h)
        kf.predict(-a_uav, h)
        e += de * h + 0.5 * (a_t - a_uav) * h * h  # exact for the held input
        de += (a_t - a_uav) * h
        if k % 33 == 32:
            kf.update(0, e, 0.01**2)
    assert kf.x[2] == pytest.approx(a_t, abs=2e-3)
    assert kf.x[0] == pytest.approx(e, abs=1e-4) and kf.x[1] == pytest.approx(de, abs=2e-3)


def test_a_bad_order_is_refused():
    with pytest.raises(ValueError, match="order = 4: expected 2 or 3"):
        KinematicFilter(4, 0.1, 0.1)
