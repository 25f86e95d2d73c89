"""The wind where the statistical tests leave a one-line error unseen (tools/mutation.py): the
exact step's noise covariance against a numerical quadrature, the incomplete gamma function
against scipy's, and the draws of the stationary initial state, each to rounding (a
statistical test over a few thousand seeds cannot see a 1 % error in a covariance)."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import gammainc

from fmus.wind import SQRT3, WindModel, incomplete_gamma_p, step_coefficients


@pytest.mark.parametrize("n", [1, 2, 3])
@pytest.mark.parametrize("x", [1e-6, 1e-3, 0.3, 0.99, 1.0, 1.5, 5.0, 40.0])
def test_the_incomplete_gamma_function_is_scipys(n, x):
    assert incomplete_gamma_p(n, x) == pytest.approx(gammainc(n, x), rel=1e-13)


@pytest.mark.parametrize("tau, h", [(20.0, 1e-3), (20.0, 0.01), (4.0, 3.0), (0.5, 1.0)])
def test_the_exact_steps_noise_is_the_quadrature_of_its_covariance(tau, h):
    """x[k+1] = Phi x[k] + n[k], n ~ N(0, pi Q), Q = int_0^h exp(-2 s / tau) [[1, s], [s, s^2]]
    ds (b h = 2 h / tau from 1e-4 to 4, both branches of the incomplete gamma function): the
    Cholesky factor (l11, 0; l21, l22) squared is pi Q, by scipy's quadrature."""
    phi, l11, l21, l22 = step_coefficients(tau, h)
    assert phi == pytest.approx(math.exp(-h / tau), rel=1e-15)
    q = [quad(lambda s, k=k: math.pi * math.exp(-2.0 * s / tau) * s**k, 0.0, h,
              epsabs=0.0, epsrel=1e-13)[0] for k in range(3)]  # fmt: skip
    L = np.array([[l11, 0.0], [l21, l22]])
    assert L @ L.T == pytest.approx(np.array([[q[0], q[1]], [q[1], q[2]]]), rel=1e-9)


def test_a_component_without_intensity_draws_nothing_and_the_others_start_stationary():
    """sigma_u = 0: the first two normal draws of ``random.Random(seed)`` are v's stationary
    state, x1 = sqrt(pi tau / 2) n1, x2 = (pi tau^2 / 4) / sqrt(pi tau / 2) n1 + sqrt(pi tau^3
    / 8) n2 (the covariance pi [[1/(2a), 1/(4a^2)], [1/(4a^2), 1/(4a^3)]] factored), and the
    output at t = 0 is v_g = (K_v / tau^2) (sqrt(3) tau x1 + (1 - sqrt(3)) x2)."""
    model = WindModel()
    model.sigma_u, model.sigma_v, model.sigma_w = 0.0, 1.5, 0.0
    model.L_v, model.V_ref, model.seed = 100.0, 5.0, 7
    model.initialize()
    tau = 100.0 / 5.0
    rng = random.Random(7)
    n1, n2 = rng.gauss(0.0, 1.0), rng.gauss(0.0, 1.0)
    s11 = math.sqrt(math.pi * tau / 2.0)
    x1, x2 = s11 * n1, math.pi * tau**2 / 4.0 / s11 * n1 + math.sqrt(math.pi * tau**3 / 8) * n2
    K = 1.5 * math.sqrt(tau / math.pi)
    v = K / tau**2 * (SQRT3 * tau * x1 + (1.0 - SQRT3) * x2)
    assert (model.wx, model.wy, model.wz) == (0.0, pytest.approx(v, rel=1e-12), 0.0)
