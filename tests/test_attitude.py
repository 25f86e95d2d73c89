"""The attitude estimator's maths (estimators/attitude/): against known rotations (scipy's
rotations as the second method), an analytic sustained turn, and the GPS monitor's cases."""

import math
import random

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from estimators.attitude import quaternion as quat
from estimators.attitude.complementary import AttitudeParameters, ComplementaryFilter
from estimators.attitude.gps import GpsMonitor

G = 9.81
D, I = 0.3, 1.05  # declination, inclination
FIELD = 50e-6 * np.array([math.cos(I) * math.cos(D), math.cos(I) * math.sin(D), -math.sin(I)])


def _zyx(phi, theta, psi):
    return Rotation.from_euler("ZYX", [psi, theta, phi])  # R = Rz(psi) Ry(theta) Rx(phi)


def test_the_quaternion_helpers_agree_with_scipy():
    rng = np.random.default_rng(2)
    for phi, theta, psi in rng.uniform([-3, -1.5, -3], [3, 1.5, 3], size=(200, 3)):
        q = quat.from_euler(phi, theta, psi)
        R = _zyx(phi, theta, psi)
        assert np.allclose(quat.rotation(q), R.as_matrix(), atol=1e-14)
        assert np.allclose(quat.to_euler(q), (phi, theta, psi), atol=1e-12)
        w = rng.normal(size=3)
        stepped = quat.rotation(quat.integrate(q, *w, 0.37))
        assert np.allclose(stepped, (R * Rotation.from_rotvec(w * 0.37)).as_matrix(), atol=1e-14)


def _constant_rate_run(params, rate, bias, gps_valid, seconds=120.0, h=1e-2):
    """The filter on ideal sensors of R(t) = R0 exp(t [rate]x) (a constant body rate: an
    analytic attitude history), the gyro biased by ``bias``, the GPS at rest with 1 cm/s of
    noise; returns the filter and the final truth."""
    n = int(round(seconds / h))
    t = np.arange(1, n + 1) * h
    truth = _zyx(0.2, -0.1, 1.0) * Rotation.from_rotvec(np.outer(t, rate))
    f_body = truth.inv().apply([0.0, 0.0, G])
    m_body = truth.inv().apply(FIELD)
    gyro = tuple(np.add(rate, bias))
    noise = random.Random(1)
    est = ComplementaryFilter(params)
    for k in range(n):
        v = (noise.gauss(0, 0.01), noise.gauss(0, 0.01), noise.gauss(0, 0.01))
        est.step(t[k], h, gyro, tuple(f_body[k]), tuple(m_body[k]), v, gps_valid)
    return est, truth[-1]


@pytest.mark.parametrize(
    "case, gps_valid, params, tolerance",
    [
        ("GPS-aided, defaults", True, {}, (0.01, 3e-5)),
        ("gravity-referenced", False, {"k_acc": 0.3}, (0.005, 1e-5)),
    ],
)
def test_the_estimate_converges_to_a_known_rotation_and_the_bias_to_the_injected(
    case, gps_valid, params, tolerance
):
    rate, bias = (0.1, -0.05, 0.2), (0.004, -0.003, 0.002)
    est, truth = _constant_rate_run(
        AttitudeParameters(mag_declination=D, **params), rate, bias, gps_valid
    )
    estimate = _zyx(est.phi, est.theta, est.psi)
    error_deg = np.degrees(np.linalg.norm((estimate.inv() * truth).as_rotvec()))
    assert error_deg < tolerance[0], case
    assert np.max(np.abs(np.subtract(est.bias, bias))) < tolerance[1], case
    assert est.gps_used == gps_valid
    # the bias-corrected rates and the yaw rate of eq (5)
    assert np.allclose((est.p, est.q_rate, est.r), rate, atol=tolerance[1])
    phi, theta = est.phi, est.theta
    assert est.psi_dot == pytest.approx(
        (math.sin(phi) * est.q_rate + math.cos(phi) * est.r) / math.cos(theta), rel=1e-12
    )


def test_the_alignment_is_exact_on_a_static_attitude():
    R = _zyx(0.3, -0.4, 2.5)
    est = ComplementaryFilter(AttitudeParameters(mag_declination=D))
    assert not est.align((0.0, 0.0, 1.0), tuple(FIELD))  # too weak: not aligned
    assert est.align(tuple(R.inv().apply([0, 0, G])), tuple(R.inv().apply(FIELD)))
    assert (est.phi, est.theta, est.psi) == pytest.approx((0.3, -0.4, 2.5), abs=1e-12)


def test_the_yaw_is_unwrapped_and_its_rate_is_the_gyro_s():
    est = ComplementaryFilter(AttitudeParameters())
    h, r = 1e-3, 1.0
    t = np.arange(1, 10001) * h
    m_body = Rotation.from_rotvec(np.outer(t, [0.0, 0.0, r])).inv().apply([1e-5, 0.0, -4e-5])
    for k in range(10000):
        est.step(t[k], h, (0.0, 0.0, r), (0.0, 0.0, G), tuple(m_body[k]), (0.0, 0.0, 0.0),
                 False)  # fmt: skip
    assert est.psi == pytest.approx(10.0, abs=1e-6)  # ten radians: no wrap
    assert est.psi_dot == pytest.approx(est.r, abs=1e-9)  # level: psi' = r (eq 5)
    assert est.psi_dot == pytest.approx(1.0, abs=1e-5)  # the gyro's, less a tiny bias


def _turn(params, gps_valid, seconds=80.0, h=1e-2, radius=6.0, omega=0.2):
    """A level circle of ``radius`` at ``omega`` (the mission's tracking turn: 0.24 m/s^2),
    yaw 0, the thrust along a + g e3 (no drag): the tilt error over the last 20 s, deg."""
    n = int(round(seconds / h))
    t = np.arange(n + 2) * h
    c, s = np.cos(omega * t), np.sin(omega * t)
    velocity = radius * omega * np.stack([-s, c, 0 * t], axis=1)
    accel = -radius * omega**2 * np.stack([c, s, 0 * t], axis=1)
    thrust = accel + [0.0, 0.0, G]
    thrust /= np.linalg.norm(thrust, axis=1)[:, None]
    phi = -np.arcsin(thrust[:, 1])  # eq (8) at psi = 0: ux = c(phi) s(theta), uy = -s(phi)
    theta = np.arctan2(thrust[:, 0], thrust[:, 2])
    truth = Rotation.from_euler("ZYX", np.stack([0 * t, theta, phi], axis=1))
    # the body rate held over each step that takes R_k to R_k+1 exactly
    rates = (truth[:-1].inv() * truth[1:]).as_rotvec() / h
    f_body = truth.inv().apply(accel + [0.0, 0.0, G])
    m_body = truth.inv().apply(FIELD)
    noise = random.Random(3)
    est = ComplementaryFilter(params)
    errors = []
    for k in range(n):
        v = velocity[k + 1] + [noise.gauss(0, 0.01) for _ in range(3)]
        est.step(t[k + 1], h, tuple(rates[k]), tuple(f_body[k + 1]), tuple(m_body[k + 1]),
                 tuple(v), gps_valid)  # fmt: skip
        if t[k + 1] > seconds - 20.0:
            e = _zyx(est.phi, est.theta, 0.0).inv() * _zyx(phi[k + 1], theta[k + 1], 0.0)
            errors.append(np.degrees(np.linalg.norm(e.as_rotvec())))
    return np.array(errors), np.degrees(np.arctan(radius * omega**2 / G))


def test_the_velocity_aided_tilt_holds_in_a_sustained_turn_where_gravity_does_not():
    """The gravity reference sees f = a + g e3 along the thrust, 'level': its tilt error is
    the turn's tilt alpha = atan(a/g), rotating at omega, through the loop with its bias
    integral k_I = k/4: ``alpha |k (j omega + k_I)| / |k k_I - omega^2 + j k omega|``
    (docs/sensors.md); aided by the GPS velocity the estimate stays on the truth."""
    aided, alpha = _turn(AttitudeParameters(mag_declination=D), True)
    assert np.max(aided) < 0.02
    k, omega = 0.2, 0.2
    gravity, _ = _turn(AttitudeParameters(mag_declination=D, k_acc=k, align_time=0.0), False)
    k_i = k / 4
    predicted = alpha * abs(k * (1j * omega + k_i)) / abs(k * k_i - omega**2 + 1j * k * omega)
    assert alpha == pytest.approx(1.40, abs=0.01)
    assert np.mean(gravity) == pytest.approx(predicted, rel=0.1)
    assert np.ptp(gravity) < 0.1 * predicted  # a steady cone, not a transient


def _oscillation(gps_rate, seconds=24.0, h=1e-3, amplitude=0.06, omega=5.0):
    """A level vehicle swinging along x, ``x = amplitude sin(omega t)`` (1.5 m/s^2 at 0.8 Hz:
    the tracking loop's oscillation), pitched along its thrust a + g e3; the GPS velocity
    exact and published at ``gps_rate`` (held in between). The pitch error over the last
    10 s, RMS [rad]."""
    n = int(round(seconds / h))
    t = np.arange(n + 2) * h
    zero = 0 * t
    velocity = np.stack([amplitude * omega * np.cos(omega * t), zero, zero], axis=1)
    accel = np.stack([-amplitude * omega**2 * np.sin(omega * t), zero, zero], axis=1)
    theta = np.arctan2(accel[:, 0], G)
    truth = Rotation.from_euler("ZYX", np.stack([zero, theta, zero], axis=1))
    rates = (truth[:-1].inv() * truth[1:]).as_rotvec() / h
    f_body = truth.inv().apply(accel + [0.0, 0.0, G])
    m_body = truth.inv().apply(FIELD)
    est = ComplementaryFilter(AttitudeParameters(mag_declination=D))
    every = int(round(1.0 / (gps_rate * h)))
    errors = []
    for k in range(n):
        held = tuple(velocity[k + 1 - (k % every)])  # the last sample, of its own instant
        est.step(t[k + 1], h, tuple(rates[k]), tuple(f_body[k + 1]), tuple(m_body[k + 1]),
                 held, True)  # fmt: skip
        if t[k + 1] > seconds - 10.0:
            errors.append(est.theta - theta[k + 1])
    return float(np.sqrt(np.mean(np.square(errors))))


def test_a_gps_held_at_its_rate_tilts_the_estimate_no_more_than_one_of_every_step():
    """A 5 Hz receiver's velocity is of its sample's instant: its innovation is taken when it
    comes. Compared with the observer at every later step it would read the vehicle's own
    acceleration since the sample (0.1 s on average) as a tilt error: 11 mrad RMS in this
    window (2 mrad 20 s later, the velocity-aided loop's transient gone), against 0.06 mrad
    (a GPS at every step: 0.03 mrad, what is left of the alignment's transient)."""
    assert _oscillation(gps_rate=1000.0) < 1e-4
    assert _oscillation(gps_rate=5.0) < 1e-4


def test_the_gps_monitor_refuses_garbage_frozen_told_and_inconsistent_samples():
    rng = random.Random(5)
    monitor = GpsMonitor(gate=1.0, max_accel=30.0, timeout=0.5)
    h, truth = 1e-3, (1.0, -0.5, 0.2)

    def good():
        return tuple(x + rng.gauss(0, 0.02) for x in truth)

    accepted = [monitor.update(k * h, good(), True, truth) for k in range(1000)]
    assert accepted[0] == (True, True)  # the first sample: accepted, the estimator resets
    assert all(a == (True, False) for a in accepted[1:]) and monitor.in_use
    spike = monitor.update(1.0, (5.0, -0.5, 0.2), True, truth)
    assert spike == (False, False) and monitor.in_use  # one outlier: refused, still in use
    # garbage (+/-100 m/s, a new draw every step), then good again
    garbage = [monitor.update(1.001 + k * h, tuple(rng.uniform(-100, 100) for _ in range(3)),
                              True, truth) for k in range(1000)]  # fmt: skip
    assert not any(a for a, _ in garbage) and not monitor.in_use
    back = [monitor.update(2.001 + k * h, good(), True, truth) for k in range(1000)]
    first = next(k for k, (a, _) in enumerate(back) if a)
    assert back[first] == (True, True) and 0.49 <= first * h <= 0.51  # plausible for 0.5 s
    # frozen: out of use once unchanged for longer than the timeout
    frozen = good()
    held = [monitor.update(3.001 + k * h, frozen, True, truth) for k in range(1200)]
    assert held[400][0] and not held[600][0]  # stale after 0.5 s
    assert not monitor.in_use  # out of use 0.5 s after the last accepted (3.501 s)
    # told: refused at once
    assert monitor.update(4.5, good(), False, truth) == (False, False)


@pytest.mark.parametrize("name, value", [("k_acc", -1.0), ("gps_gate", 0.0),
                                         ("acc_band", math.nan)])  # fmt: skip
def test_a_bad_parameter_is_named(name, value):
    with pytest.raises(ValueError, match=f"{name} = "):
        ComplementaryFilter(AttitudeParameters(**{name: value}))
    with pytest.raises(ValueError, match="timeout = "):
        GpsMonitor(1.0, 30.0, -1.0)
