"""The Quadrotor's accelerometer (f = R^T (xi'' + g e3), body frame) and its GPS denial:
through FMI against an analytic hover and finite differences of the recorded velocity, and the
other outputs unchanged by the accelerometer's own noise stream."""

import math

import numpy as np
import pytest

from estimators.geometry import apply_transpose, rotation_zyx
from fmus.quadrotor import QuadrotorModel
from quadtrack import simulate_single

M, G, B = 0.65, 9.81, 3.13e-5
W_HOVER = math.sqrt(M * G / (4 * B))
ACC = ["imu_ax", "imu_ay", "imu_az"]
GPS = ["gps_x", "gps_y", "gps_z", "gps_vx", "gps_vy", "gps_vz"]
NOISE = {"gps_pos_noise": 0.02, "gps_vel_noise": 0.02, "imu_att_noise": 1e-3, "alt_noise": 0.02}


def _hover(fmu, **values):
    return simulate_single(
        fmu("Quadrotor"), stop_time=0.2, start_values={"z0": 1.0, **values},
        inputs={f"w{i}": W_HOVER for i in range(1, 5)},
    )  # fmt: skip


def test_at_hover_the_accelerometer_reads_g_up_and_on_the_ground_too(fmu):
    hover = _hover(fmu)
    assert np.allclose(hover["imu_az"], G, atol=1e-9) and np.allclose(hover["imu_ax"], 0.0)
    resting = simulate_single(fmu("Quadrotor"), stop_time=0.05, start_values={"z0": 0.0})
    assert np.all(resting["imu_az"] == G) and np.all(resting["imu_ay"] == 0.0)


def test_the_specific_force_is_the_finite_difference_of_the_velocity_plus_gravity(fmu):
    """A manoeuvre with roll, pitch and yaw torques: R^T ((v_k+1 - v_k-1) / 2 dt + g e3) at
    the recorded attitude equals the accelerometer to second order in dt."""

    def commands(t):
        return {"w1": W_HOVER * (1.0 + 0.05 * math.sin(3 * t)), "w2": W_HOVER * 1.04,
                "w3": W_HOVER * (1.0 - 0.05 * math.sin(3 * t)), "w4": W_HOVER * 0.99}  # fmt: skip

    r = simulate_single(fmu("Quadrotor"), stop_time=1.0, start_values={"z0": 5.0},
                        inputs=commands)  # fmt: skip
    dt = 1e-3
    errors = []
    for k in range(1, len(r) - 1, 7):
        a = [(r[v][k + 1] - r[v][k - 1]) / (2 * dt) for v in ("vx", "vy", "vz")]
        R = rotation_zyx(r["phi"][k], r["theta"][k], r["psi"][k])
        f = apply_transpose(R, (a[0], a[1], a[2] + G))
        errors.append(np.subtract(f, [r[name][k] for name in ACC]))
    assert np.max(np.abs(errors)) < 1e-4
    assert np.max(np.abs(r["theta"])) > 0.01  # the manoeuvre did tilt


def test_the_accelerometer_noise_is_seeded_and_changes_no_other_output(fmu):
    quiet = _hover(fmu, seed=3, **NOISE)
    noisy = _hover(fmu, seed=3, imu_acc_noise=0.05, **NOISE)
    assert np.std(noisy["imu_az"] - G) == pytest.approx(0.05, rel=0.3)
    for name in quiet.dtype.names:
        if name not in ACC:
            assert np.array_equal(quiet[name], noisy[name]), name


def test_gps_denial_freezes_or_garbles_the_gps_and_nothing_else(fmu):
    free = _hover(fmu, seed=3, **NOISE)
    frozen = _hover(fmu, seed=3, gps_denied_from=0.1, **NOISE)
    garbage = _hover(fmu, seed=3, gps_denied_from=0.1, gps_denied_mode=1, **NOISE)
    after = free["time"] >= 0.1 - 1e-9
    last = np.flatnonzero(~after)[-1]
    for name in GPS:
        assert np.array_equal(free[name][~after], frozen[name][~after])
        assert np.all(frozen[name][after] == free[name][last])  # held at the last value
        assert np.max(np.abs(garbage[name][after] - free[name][last])) > 10.0
    for name in free.dtype.names:
        if name not in GPS:
            assert np.array_equal(free[name], garbage[name]), name


def test_a_bad_denial_mode_is_refused():
    model = QuadrotorModel(gps_denied_mode=2)
    with pytest.raises(Exception, match="gps_denied_mode"):
        model.initialize()
