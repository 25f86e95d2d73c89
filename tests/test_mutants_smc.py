"""The SMC kernel where the other tests leave a one-line error unseen (tools/mutation.py): the
integral surface worked by hand, the thrust's clip flags at and beyond their bounds, the
attitude references against scipy's rotation, and the rotor mixing's priorities with a
non-zero minimum rotor speed, each case worked out by hand with ``b = l = d = 1``."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from estimators.geometry import wrap_angle
from fmus.controller import SlidingModeControllerModel
from fmus.kernels import smc

# -- the integral sliding surface ------------------------------------------------------------

#: lambda, K, D, Phi, q: a wide boundary layer (|S| < Phi in the cases below)
GAINS = (2.0, 1.0, 0.5, 10.0, 3.0)


@pytest.mark.parametrize("ki", [0.5, 1.0])
def test_the_integral_surface_and_law_by_hand(ki):
    e, de, integral, ff, dt = 0.1, 0.2, 0.3, 0.7, 0.01
    S, v, after = smc.integral_reaching_law(e, de, integral, ki, GAINS, ff, dt)
    S_hand = 0.2 + 2.0 * 0.1 + ki * 0.3
    assert S == pytest.approx(S_hand, rel=1e-14)
    v_hand = 0.7 + ki * 0.1 + 2.0 * 0.2 + 1.5 * (S_hand / 10.0) + 3.0 * S_hand
    assert v == pytest.approx(v_hand, rel=1e-14)
    assert after == pytest.approx(0.3 + 0.1 * 0.01, rel=1e-14)  # inside the layer: it grows


def test_without_integral_gain_the_integral_stays_and_the_law_is_the_plain_one():
    e, de, integral, ff = 0.1, 0.2, 0.3, 0.7
    S, v, after = smc.integral_reaching_law(e, de, integral, 0.0, GAINS, ff, 0.01)
    assert after == 0.3  # it never grows with ki = 0, even inside the layer
    assert (S, v) == smc.reaching_law(e, de, *GAINS, ff)
    assert S == pytest.approx(0.4, rel=1e-14)


@pytest.mark.parametrize("e", [4.0, -6.0, 5.0 / 3.0])
def test_outside_the_boundary_layer_or_on_it_the_integral_is_held(e):
    # S = 0 + 3 e + 1 * 5 = 17, -13 (|S| > Phi = 10), 10 (on the boundary: held too)
    _S, _v, after = smc.integral_reaching_law(e, 0.0, 5.0, 1.0, (3.0, 1.0, 0.5, 10.0, 3.0),
                                              0.0, 0.01)  # fmt: skip
    assert after == 5.0


def test_the_plain_law_without_feedforward():
    S, v = smc.reaching_law(0.1, 0.2, *GAINS)
    assert (S, v) == pytest.approx((0.4, 2.0 * 0.2 + 1.5 * 0.04 + 3.0 * 0.4), rel=1e-14)


# -- the thrust command ----------------------------------------------------------------------


def test_the_thrust_clip_flag_at_its_bounds_and_beyond():
    # b = 1, w in [0.5, 1]: U1 in [1, 4]; m = 1 level: U1_req = a_z
    assert smc.thrust(4.0, 0.0, 0.0, 1.0, 1.0, 0.5, 1.0) == (4.0, 0.0)  # on the top: not cut
    assert smc.thrust(1.0, 0.0, 0.0, 1.0, 1.0, 0.5, 1.0) == (1.0, 0.0)  # on the floor
    assert smc.thrust(2.5, 0.0, 0.0, 1.0, 1.0, 0.5, 1.0) == (2.5, 0.0)
    assert smc.thrust(4.5, 0.0, 0.0, 1.0, 1.0, 0.5, 1.0) == (4.0, 1.0)
    assert smc.thrust(0.5, 0.0, 0.0, 1.0, 1.0, 0.5, 1.0) == (1.0, -1.0)
    assert smc.thrust(-3.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0) == (0.0, 0.0)  # cannot pull down


def test_the_tilt_compensation_stops_at_cos_cos_one_half():
    # cos(phi) cos(theta) = cos(1)^2 = 0.29 < 0.5: the division is by 0.5
    assert smc.thrust(1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 10.0) == (2.0, 0.0)
    c = math.cos(0.6) * math.cos(0.3)  # 0.79: compensated in full
    U1, _ = smc.thrust(1.0, 0.6, 0.3, 0.8, 1.0, 0.0, 10.0)
    assert U1 == pytest.approx(0.8 / c, rel=1e-14)


# -- the attitude references -----------------------------------------------------------------


def horizontal_thrust_direction(phi, theta, psi):
    """The horizontal part of the body z axis in the inertial frame (Z-Y-X Euler angles)."""
    return Rotation.from_euler("ZYX", [psi, theta, phi]).as_matrix()[:2, 2]


@pytest.mark.parametrize("psi", [0.3, -2.2, 3.0])
def test_the_references_tilt_the_thrust_along_the_horizontal_demand(psi):
    fx, fy, U1 = 0.2, -0.1, 2.0
    phi, theta, limited = smc.attitude_references(fx, fy, U1, psi, 0.5)
    assert not limited
    assert horizontal_thrust_direction(phi, theta, psi) == pytest.approx((0.1, -0.05), abs=1e-14)


@pytest.mark.parametrize("psi", [0.3, -2.2])
def test_a_demand_beyond_the_tilt_limit_is_cut_to_it_direction_kept(psi):
    phi, theta, limited = smc.attitude_references(10.0, 5.0, 2.0, psi, 0.5)
    assert limited
    cut = [math.sin(0.5) * x / math.sqrt(5.0) for x in (2.0, 1.0)]
    assert horizontal_thrust_direction(phi, theta, psi) == pytest.approx(cut, rel=1e-12)


def test_the_references_without_thrust_divide_by_a_nanonewton():
    phi, theta, limited = smc.attitude_references(1e-13, 0.0, 0.0, 0.0, 0.5)
    assert not limited and phi == 0.0
    assert theta == pytest.approx(math.asin(1e-4), rel=1e-12)


# -- the mixing, b = l = d = 1, w in [1, 4]: s = w^2 in [1, 16] -------------------------------


def produced(w):
    """Eq (3) with b = l = d = 1: (U1, U2, U3, U4) of the rotor speeds."""
    s1, s2, s3, s4 = (x * x for x in w)
    return (s1 + s2 + s3 + s4, s3 - s1, s4 - s2, s1 - s2 + s3 - s4)


#: (U1, U2, U3, U4) demanded -> the squared rotor speeds s1..s4 worked out by hand
CASES = {
    "feasible": ((21.5, 2.25, -6.75, -1.0), (4.0, 9.0, 6.25, 2.25)),
    "yaw cut": ((21.5, 2.25, -6.75, 100.0), (5.25, 7.75, 7.5, 1.0)),
    "yaw cut low": ((21.5, 2.25, -6.75, -100.0), (1.0, 12.0, 3.25, 5.25)),
    "thrust cut": ((100.0, 2.25, -6.75, 0.0), (13.75, 16.0, 16.0, 9.25)),
    "thrust floor": ((0.0, 2.25, -6.75, 0.0), (1.0, 7.75, 3.25, 1.0)),
    "roll cut": ((21.5, 100.0, 0.0, 0.0), (1.0, 2.25, 16.0, 2.25)),
    "roll cut negative": ((21.5, -100.0, 0.0, 0.0), (16.0, 2.25, 1.0, 2.25)),
    "pitch cut": ((21.5, 0.0, 100.0, 0.0), (2.25, 1.0, 2.25, 16.0)),
    "pitch cut negative": ((21.5, 0.0, -100.0, 0.0), (2.25, 16.0, 2.25, 1.0)),
}


@pytest.mark.parametrize("case", list(CASES))
def test_the_mixing_by_hand_with_a_minimum_rotor_speed(case):
    demand, squares = CASES[case]
    out = smc.mix(*demand, 1.0, 1.0, 1.0, 1.0, 4.0)
    assert out[:4] == pytest.approx([math.sqrt(s) for s in squares], rel=1e-14)
    assert out[4:] == pytest.approx(produced(out[:4]), rel=1e-12, abs=1e-12)


def test_the_mixing_scales_by_b_l_and_d():
    # the feasible case with b = 2, l = 0.5, d = 0.25: the same rotor speeds
    U1, U2, U3, U4 = 21.5 * 2.0, 2.25 * 1.0, -6.75 * 1.0, -1.0 * 0.25
    out = smc.mix(U1, U2, U3, U4, 2.0, 0.5, 0.25, 1.0, 4.0)
    assert out[:4] == pytest.approx((2.0, 3.0, 2.5, 1.5), rel=1e-14)
    assert out[4:] == pytest.approx((U1, U2, U3, U4), rel=1e-14)


def test_a_demand_on_the_tilt_limit_is_not_limited():
    h_max = math.sin(0.5)
    _phi, theta, limited = smc.attitude_references(h_max, 0.0, 1.0, 0.0, 0.5)
    assert not limited and theta == pytest.approx(0.5, rel=1e-14)


# -- the small pieces ------------------------------------------------------------------------


def test_sat_clips_both_ways_and_is_linear_inside():
    assert [smc.sat(s, 1.0) for s in (-1.5, -0.5, 0.5, 1.5)] == [-1.0, -0.5, 0.5, 1.0]


def test_the_kernels_wrap_angle_is_the_geometrys_to_the_last_bit():
    """The FMU's law and the in-process estimators wrap the same angle to the same bits."""
    angles = np.random.default_rng(5).uniform(-20.0, 20.0, 2000)
    assert [smc.wrap_angle(a) for a in angles] == [wrap_angle(a) for a in angles]


def test_the_torques_by_hand_with_unequal_inertias():
    # Ixx = 1, Iyy = 2, Izz = 4, Jr = 0.5; Wr = -1 + 2 - 3 + 4 = 2; p, q, r = 1, -2, 3
    U2, U3, U4 = smc.torques(0.1, 0.2, 0.3, (1.0, -2.0, 3.0), (1.0, 2.0, 4.0, 0.5),
                             (0.01, 0.02, 0.03), (1.0, 2.0, 3.0, 4.0))  # fmt: skip
    assert U2 == pytest.approx(0.1 - (2 - 4) * -2 * 3 + 0.5 * 2 * -2 + 0.01 * 1, rel=1e-14)
    assert U3 == pytest.approx(0.4 - (4 - 1) * 1 * 3 - 0.5 * 2 * 1 - 0.02 * 4, rel=1e-14)
    assert U4 == pytest.approx(1.2 - (1 - 2) * 1 * -2 + 0.03 * 9, rel=1e-14)


def test_the_law_passes_each_outer_loop_its_integral_and_step():
    """With integral gains, law()'s surfaces and integrals are each axis's integral law on
    that axis's own error, integral and step (a wiring check: the maths is checked above)."""
    model = SlidingModeControllerModel()
    c = {name: getattr(model, name) for name in smc.PARAMS}
    c.update(lambda_i_x=0.4, lambda_i_y=0.6, lambda_i_z=0.8)
    state = dict(ex=0.03, ey=-0.02, ez=0.01, dex=-0.01, dey=0.005, dez=-0.002, psi_d=0.0,
                 phi=0.0, theta=0.0, psi=0.0, p=0.0, q=0.0, r=0.0, vx=0.1, vy=-0.1, vz=0.05,
                 ddx_d=0.0, ddy_d=0.0, ddz_d=0.0)  # fmt: skip
    integrals, dt = (0.01, -0.02, 0.03), 0.004
    out = smc.law(tuple(state[n] for n in smc.INPUTS), tuple(c[n] for n in smc.PARAMS),
                  (230.0,) * 4, integrals, dt)  # fmt: skip
    named = dict(zip(smc.OUTPUTS, out[:16]))
    for k, axis in enumerate("xyz"):
        gains = tuple(c[f"{g}_{axis}"] for g in ("lambda", "K", "D", "Phi", "q"))
        ff = (c["g"] if axis == "z" else 0.0) + c[f"kft{axis}"] / c["m"] * state[f"v{axis}"]
        S, _v, after = smc.integral_reaching_law(state[f"e{axis}"], state[f"de{axis}"],
                                                 integrals[k], c[f"lambda_i_{axis}"], gains,
                                                 ff, dt)  # fmt: skip
        assert named[f"S_{axis}"] == pytest.approx(S, rel=1e-12), axis
        assert after == pytest.approx(integrals[k] + state[f"e{axis}"] * dt, rel=1e-12), axis
        assert out[16 + k] == pytest.approx(after, rel=1e-12), axis
