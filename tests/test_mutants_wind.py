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

from fmus.model import ModelError
from fmus.wind import SQRT3, WindModel, gust, incomplete_gamma_p, step_coefficients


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


def dryden_v_state(rng, tau):
    """The stationary state of a second-order component from the next two draws of ``rng``:
    x1 = sqrt(pi tau / 2) n1, x2 = (pi tau^2 / 4) / sqrt(pi tau / 2) n1 + sqrt(pi tau^3 / 8) n2
    (the covariance pi [[1/(2a), 1/(4a^2)], [1/(4a^2), 1/(4a^3)]] factored)."""
    n1, n2 = rng.gauss(0.0, 1.0), rng.gauss(0.0, 1.0)
    s11 = math.sqrt(math.pi * tau / 2.0)
    return s11 * n1, math.pi * tau**2 / 4.0 / s11 * n1 + math.sqrt(math.pi * tau**3 / 8) * n2


def dryden_v(sigma, tau, x1, x2):
    """v_g = (K_v / tau^2) (sqrt(3) tau x1 + (1 - sqrt(3)) x2), K_v = sigma sqrt(tau / pi)."""
    return sigma * math.sqrt(tau / math.pi) / tau**2 * (SQRT3 * tau * x1 + (1.0 - SQRT3) * x2)


def test_a_component_without_intensity_draws_nothing_and_the_others_start_stationary():
    """sigma_u = sigma_w = 0: the normal draws of ``random.Random(seed)`` are v's alone, its
    stationary state first, then one step's x1 <- phi x1 + l11 n1, x2 <- phi (x2 + h x1) +
    l21 n1 + l22 n2, each value to rounding."""
    model = WindModel()
    model.sigma_u, model.sigma_v, model.sigma_w = 0.0, 1.0, 0.0
    model.L_v, model.V_ref, model.seed = 100.0, 5.0, 7
    model.initialize()
    tau, h = 100.0 / 5.0, 0.3
    rng = random.Random(7)
    x1, x2 = dryden_v_state(rng, tau)
    assert (model.wx, model.wy, model.wz) == (0.0, pytest.approx(dryden_v(1.0, tau, x1, x2),
                                                                 rel=1e-12), 0.0)  # fmt: skip
    model.step(0.0, h)
    phi, l11, l21, l22 = step_coefficients(tau, h)
    n1, n2 = rng.gauss(0.0, 1.0), rng.gauss(0.0, 1.0)
    x1, x2 = phi * x1 + l11 * n1, phi * (x2 + h * x1) + l21 * n1 + l22 * n2
    assert (model.wx, model.wy, model.wz) == (0.0, pytest.approx(dryden_v(1.0, tau, x1, x2),
                                                                 rel=1e-12), 0.0)  # fmt: skip


def test_the_along_wind_turbulence_adds_to_the_mean_wind():
    """sigma_u alone, the mean wind along +x: wx = W + u_g, u_g = (K_u / tau) x1 with
    K_u = sigma sqrt(2 tau / pi) and x1 = sqrt(pi tau / 2) n1: u_g = sigma n1."""
    model = WindModel()
    model.wind_speed, model.sigma_u, model.L_u, model.V_ref, model.seed = 3.0, 0.8, 50.0, 5.0, 2
    model.initialize()
    n1 = random.Random(2).gauss(0.0, 1.0)
    assert (model.wx, model.wy, model.wz) == (pytest.approx(3.0 + 0.8 * n1, rel=1e-12), 0.0, 0.0)


def test_a_unit_gust_peaks_at_one():
    assert gust(1.5, 1.0, 1.0, 1.0) == pytest.approx(1.0, rel=1e-15)
    assert gust(0.99, 1.0, 1.0, 1.0) == 0.0 and gust(2.01, 1.0, 1.0, 1.0) == 0.0


@pytest.mark.parametrize("name", ["L_u", "L_v", "L_w", "V_ref", "gust_length"])
def test_each_scale_and_speed_must_be_positive(name):
    with pytest.raises(ModelError, match=rf"parameter {name} = 0.0: expected a finite number > 0"):
        WindModel(**{name: 0.0}).initialize()


@pytest.mark.parametrize("name", ["wind_direction", "gust_start", "gust_amplitude",
                                  "gust_direction"])  # fmt: skip
def test_each_angle_and_the_gust_must_be_finite(name):
    with pytest.raises(ModelError, match=rf"parameter {name} = nan: expected a finite number$"):
        WindModel(**{name: math.nan}).initialize()
