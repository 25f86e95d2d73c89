"""Tests of estimators.geometry against independent numpy rotations."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from estimators.geometry import (
    apply,
    apply_transpose,
    euler_rates,
    matmul,
    rotation_zyx,
    thrust_direction,
    wrap_angle,
)
from tests.helpers.geometry import Rx, Ry, Rz

angle = st.floats(-3.0, 3.0)
tilt = st.floats(-1.4, 1.4)


@given(angle, tilt, angle)
def test_rotation_is_zyx_and_its_third_column_is_the_thrust_direction(phi, theta, psi):
    R = np.array(rotation_zyx(phi, theta, psi))
    assert np.allclose(R, Rz(psi) @ Ry(theta) @ Rx(phi), atol=1e-14)
    assert np.allclose(R[:, 2], thrust_direction(phi, theta, psi), atol=1e-15)


@given(angle, tilt, angle)
def test_matrix_helpers(phi, theta, psi):
    a = rotation_zyx(phi, theta, psi)
    b = rotation_zyx(psi, 0.5 * theta, phi)
    v = (0.3, -1.2, 2.0)
    assert np.allclose(matmul(a, b), np.array(a) @ np.array(b), atol=1e-14)
    assert np.allclose(apply(a, v), np.array(a) @ v, atol=1e-14)
    assert np.allclose(apply_transpose(a, v), np.array(a).T @ v, atol=1e-14)


@given(angle, tilt, angle, st.floats(-5, 5), st.floats(-5, 5), st.floats(-5, 5))
def test_euler_rates_integrate_the_rotation(phi, theta, psi, p, q, r):
    """R' = R [Omega]x: the Euler rates reproduce the body rates to first order."""
    h = 1e-7
    rates = euler_rates(phi, theta, p, q, r)
    R0 = np.array(rotation_zyx(phi, theta, psi))
    R1 = np.array(rotation_zyx(*(a + h * d for a, d in zip((phi, theta, psi), rates))))
    W = R0.T @ (R1 - R0) / h
    assert np.allclose(
        (W[2, 1], W[0, 2], W[1, 0]),
        (p, q, r),
        atol=1e-4 * (1 + abs(p) + abs(q) + abs(r)) / math.cos(theta) ** 2,
    )


def test_wrap_angle():
    assert wrap_angle(math.pi) == -math.pi
    assert wrap_angle(-math.pi) == -math.pi
    assert abs(wrap_angle(3 * math.pi + 0.1) - (-math.pi + 0.1)) < 1e-12
    assert wrap_angle(0.5) == 0.5
