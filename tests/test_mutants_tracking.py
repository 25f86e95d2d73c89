"""The target-motion filter where the other tests leave a one-line error unseen
(tools/mutation.py): its written-out predict and update against the generic matrix equations
(numpy, with F, G, Q by Van Loan's matrix exponentials) from a full covariance, every entry
non-zero (a filter started diagonal leaves some products at zero for the first steps), with
the step changed between predictions (the cached F, G, Q)."""

from __future__ import annotations

import numpy as np
import pytest

from estimators.tracking.target_motion import KinematicFilter
from tests.helpers.references import van_loan


def full_covariance(order: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(order, order))
    return A @ A.T + 0.3 * np.eye(order)  # symmetric positive definite, no zero entry


def started(order: int, seed: int) -> tuple[KinematicFilter, np.ndarray, np.ndarray]:
    kf = KinematicFilter(order, q=0.7, sigma_u=0.2)
    x = np.random.default_rng(seed + 100).normal(size=order)
    P = full_covariance(order, seed)
    kf.x, kf.P = list(x), P.tolist()
    return kf, x, P


@pytest.mark.parametrize("order", [2, 3])
def test_predict_is_the_generic_kalman_prediction_at_each_step_size(order):
    kf, x, P = started(order, seed=order)
    for h, u in ((0.01, 0.8), (0.05, -1.3), (0.01, 0.4)):  # the step changes, then comes back
        F, G, Q = van_loan(order, h, 0.7, 0.2)
        x, P = F @ x + G * u, F @ P @ F.T + Q
        kf.predict(u, h)
        assert kf.x == pytest.approx(x, rel=1e-11, abs=1e-13), h
        assert np.array(kf.P) == pytest.approx(P, rel=1e-11, abs=1e-13), h


@pytest.mark.parametrize("order, i", [(2, 0), (2, 1), (3, 0), (3, 1), (3, 2)])
def test_update_is_the_generic_kalman_update_of_each_state(order, i):
    kf, x, P = started(order, seed=10 + order + i)
    z, r = 0.9, 0.05
    H = np.eye(order)[i : i + 1]
    S = H @ P @ H.T + r
    K = P @ H.T / S
    x, P = x + (K * (z - H @ x)).ravel(), (np.eye(order) - K @ H) @ P
    kf.update(i, z, r)
    assert kf.x == pytest.approx(x, rel=1e-12, abs=1e-14)
    assert np.array(kf.P) == pytest.approx(P, rel=1e-12, abs=1e-14)


@pytest.mark.parametrize("order", [2, 3])
def test_reset_starts_at_the_state_with_a_diagonal_covariance(order):
    kf = KinematicFilter(order, q=0.7, sigma_u=0.2)
    kf.reset([1.0, -2.0, 3.0, 9.0], [0.5, 2.0, 3.0, 7.0])
    assert kf.x == [1.0, -2.0, 3.0][:order]
    expected = np.diag([0.25, 4.0, 9.0][:order])
    assert np.array_equal(np.array(kf.P), expected)


@pytest.mark.parametrize("order", [2, 3])
def test_a_fresh_filter_starts_at_rest_and_certain(order):
    """Before any reset: x = 0, P = 0, so the first prediction is x = G u, P = Q exactly."""
    kf = KinematicFilter(order, q=0.7, sigma_u=0.2)
    kf.predict(1.5, 0.02)
    _F, G, Q = van_loan(order, 0.02, 0.7, 0.2)
    assert kf.x == pytest.approx(G * 1.5, rel=1e-12, abs=1e-15)
    assert np.array(kf.P) == pytest.approx(Q, rel=1e-10, abs=1e-18)
