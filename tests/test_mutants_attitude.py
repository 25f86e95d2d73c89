"""The attitude estimator's maths where the other tests leave a one-line error unseen
(tools/mutation.py): the quaternion step at a rate too small for its sine, a drifted
quaternion renormalised, the Euler angles at gimbal lock, the GPS monitor at each of its
bounds; references are scipy's rotations and hand-worked cases (exact binary fractions)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from estimators.attitude import quaternion as quat
from estimators.attitude.gps import GpsMonitor


def _matrix(q):
    return np.array(quat.rotation(q))


def test_a_rate_below_the_small_angle_threshold_still_turns_by_omega_h():
    # |omega| h / 2 = 1.9e-10 rad: the branch without the sine. The step's rotation is still
    # exp(h [omega]x), which scipy computes from the rotation vector omega h.
    start = (0.9, 0.1, -0.3, 0.3)
    start = tuple(np.divide(start, np.linalg.norm(start)))
    omega, h = np.array([1e-7, -2e-7, 3e-7]), 1e-3
    stepped = quat.integrate(start, *omega, h)
    R0 = Rotation.from_quat([*start[1:], start[0]])  # scipy: scalar last
    expected = (R0 * Rotation.from_rotvec(omega * h)).as_matrix()
    # the turn itself is 3.7e-10 rad: a step of half or three times it is off by 1e-10
    np.testing.assert_allclose(_matrix(stepped) - R0.as_matrix(),
                               expected - R0.as_matrix(), rtol=0, atol=1e-14)


@pytest.mark.parametrize("omega", [(0.0, 0.0, 0.0), (0.4, -1.1, 2.0)])
def test_a_drifted_quaternion_comes_back_unit_and_the_same_rotation(omega):
    # a quaternion off its unit norm by 1 % (the drift of many unnormalised steps) stands for
    # the same rotation; the step returns it normalised
    unit = quat.from_euler(0.3, -0.2, 1.4)
    drifted = tuple(1.01 * c for c in unit)
    h = 0.01
    stepped = quat.integrate(drifted, *omega, h)
    assert math.fsum(c * c for c in stepped) == pytest.approx(1.0, abs=4e-16)
    expected = (Rotation.from_euler("ZYX", [1.4, -0.2, 0.3])
                * Rotation.from_rotvec(np.multiply(omega, h))).as_matrix()  # fmt: skip
    np.testing.assert_allclose(_matrix(stepped), expected, rtol=0, atol=1e-14)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_the_pitch_at_gimbal_lock_is_a_right_angle_even_past_one_by_rounding(sign):
    # q = (s, 0, sign s, 0) with s the double just above 1/sqrt(2): a pitch of sign pi/2,
    # where 2 (w y - x z) = sign (1 + 2 ulp) rounds past one and must be clamped
    s = 0.7071067811865476
    assert sign * 2.0 * (s * sign * s) > 1.0
    # (roll and yaw are not apart at gimbal lock: only the pitch is checked)
    assert quat.to_euler((s, 0.0, sign * s, 0.0))[1] == sign * math.pi / 2


def test_the_gps_monitor_at_each_of_its_bounds():
    # the module docstring's rules on hand-worked cases, in exact binary fractions so that
    # every bound is met with equality: gate 1 m/s, 32 m/s^2, timeout 0.5 s
    monitor = GpsMonitor(gate=1.0, max_accel=32.0, timeout=0.5)
    assert monitor.in_use is False  # nothing accepted yet

    def update(now, v, v_hat=None, valid=True):
        return monitor.update(now, v, valid, v if v_hat is None else v_hat)

    assert update(10.0, (0.0, 0.0, 1.0)) == (True, True)  # the first sample
    # a jump of |(0, 3, 4)| = 5 = gate + max_accel dt (dt = 1/8 s) is plausible; the offsets in
    # z are where a sum for the difference would show
    assert update(10.125, (0.0, 3.0, 5.0)) == (True, False)
    # |(0, 3, 4.5)| = 5.41 > 1 + 32 / 8: implausible, even with the estimator agreeing
    assert update(10.25, (0.0, 6.0, 9.5)) == (False, False) and monitor.in_use
    # a plausible new sample ends the refusal; in use, exactly gate from v_hat is consistent
    assert update(10.5, (0.0, 6.0, 10.5), v_hat=(0.0, 6.0, 11.5)) == (True, False)
    # told: refused; still in use exactly timeout after the last accepted, not after
    assert update(11.0, (0.0, 6.0, 10.5), valid=False) == (False, False) and monitor.in_use
    assert update(11.125, (0.0, 6.0, 10.5), valid=False) == (False, False)
    assert monitor.in_use is False
    # out of use: a plausible stream brings it back after timeout, not before; a value held
    # for exactly timeout is not yet stale
    assert update(11.25, (0.0, 6.0, 11.0)) == (False, False)
    assert update(11.75, (0.0, 6.0, 11.0)) == (True, True) and monitor.in_use


@pytest.mark.parametrize("name", ["gate", "max_accel", "timeout"])
@pytest.mark.parametrize("value", [0.0, -1.0, math.inf, math.nan])
def test_each_bad_gps_monitor_parameter_is_named(name, value):
    values = {"gate": 1.0, "max_accel": 30.0, "timeout": 0.5} | {name: value}
    with pytest.raises(ValueError, match=f"^{name} = {value}: expected a finite number > 0$"):
        GpsMonitor(**values)
