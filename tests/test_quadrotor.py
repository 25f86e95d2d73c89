"""The Quadrotor plant: through FMI on the built FMU, against analytic cases and invariants."""

import math
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from fmus.fmi.build import build_fmu
from fmus.quadrotor import QuadrotorModel
from orchestrator.errors import SlaveError
from quadtrack import simulate_single

M, G, B = 0.65, 9.81, 3.13e-5
W_HOVER = math.sqrt(M * G / (4 * B))


def rotors(w1, w2, w3, w4):
    return {"w1": w1, "w2": w2, "w3": w3, "w4": w4}


def test_fmu_validates_and_every_variable_is_described(fmu):
    path = fmu("Quadrotor")
    assert validate_fmu(str(path)) == []
    description = read_model_description(str(path))
    assert all(v.description for v in description.modelVariables)
    units = {v.name: v.unit for v in description.modelVariables}
    assert units["w1"] == "rad/s" and units["x"] == "m" and units["m"] == "kg"


def test_build_is_cached_and_bundles_a_private_package(fmu):
    path = fmu("Quadrotor")
    again = build_fmu("Quadrotor")
    assert not again.rebuilt and again.path == path
    with zipfile.ZipFile(path) as archive:
        names = archive.namelist()
        module = archive.read("resources/slavemodule.txt").decode().strip()
    assert module.startswith("qt_quadrotor_")
    assert f"resources/{module}_src/fmus/quadrotor.py" in names
    assert not any(n.startswith("resources/fmus/") for n in names)


def test_hover_holds_position_and_attitude(fmu):
    result = simulate_single(
        fmu("Quadrotor"),
        stop_time=10.0,
        step=1e-3,
        start_values={"z0": 1.0},
        inputs=rotors(W_HOVER, W_HOVER, W_HOVER, W_HOVER),
        outputs=["x", "y", "z", "phi", "theta", "psi"],
    )
    assert np.max(np.abs(result["z"] - 1.0)) < 1e-3
    assert np.max(np.abs(result["x"])) < 1e-3 and np.max(np.abs(result["y"])) < 1e-3
    for angle in ("phi", "theta", "psi"):
        assert np.max(np.abs(result[angle])) < 1e-6


def test_free_fall_matches_linear_drag_solution_then_rests(fmu):
    z0, kftz = 10.0, 0.2  # the default rotor drag: landing at 1.54 s
    result = simulate_single(
        fmu("Quadrotor"),
        stop_time=2.0,
        step=1e-3,
        start_values={"z0": z0},
        inputs=rotors(0, 0, 0, 0),
        outputs=["z", "vz", "on_ground"],
    )
    k = kftz / M
    t = result["time"]
    # z'' = -g - k z'  =>  z = z0 - g t / k + g (1 - exp(-k t)) / k^2
    analytic = z0 - G * t / k + G * (1 - np.exp(-k * t)) / k**2
    airborne = analytic > 0.05
    assert np.max(np.abs(result["z"][airborne] - analytic[airborne])) < 1e-9 * z0 + 1e-8
    landed = t > 1.6
    assert np.all(result["z"][landed] == 0.0) and np.all(result["vz"][landed] == 0.0)
    assert result["on_ground"][-1]


def test_rests_on_the_ground_with_motors_off(fmu):
    result = simulate_single(
        fmu("Quadrotor"),
        stop_time=1.0,
        step=1e-3,
        inputs=rotors(0, 0, 0, 0),
        outputs=["z", "on_ground"],
    )
    assert result["z"][0] == pytest.approx(0.1)
    assert result["z"][-1] == 0.0 and result["on_ground"][-1]


def _short_manoeuvre(fmu, w):
    return simulate_single(
        fmu("Quadrotor"),
        stop_time=0.5,
        step=1e-3,
        start_values={"z0": 5.0},
        inputs=w,
        outputs=["phi", "theta", "psi", "vx", "vy"],
    )


def test_roll_torque_raises_phi_and_pushes_towards_minus_y(fmu):
    d = 2.0  # U2 = l b (w3^2 - w1^2) > 0
    r = _short_manoeuvre(fmu, rotors(W_HOVER - d, W_HOVER, W_HOVER + d, W_HOVER))
    assert r["phi"][-1] > 0.01 and r["vy"][-1] < 0 and abs(r["theta"][-1]) < 1e-4


def test_pitch_torque_raises_theta_and_pushes_towards_plus_x(fmu):
    d = 2.0  # U3 = l b (w4^2 - w2^2) > 0
    r = _short_manoeuvre(fmu, rotors(W_HOVER, W_HOVER - d, W_HOVER, W_HOVER + d))
    assert r["theta"][-1] > 0.01 and r["vx"][-1] > 0 and abs(r["phi"][-1]) < 1e-4


def test_yaw_torque_turns_psi_positive(fmu):
    d = 5.0  # U4 = d (w1^2 - w2^2 + w3^2 - w4^2) > 0
    r = _short_manoeuvre(fmu, rotors(W_HOVER + d, W_HOVER - d, W_HOVER + d, W_HOVER - d))
    assert r["psi"][-1] > 1e-3 and abs(r["phi"][-1]) < 1e-9 and abs(r["theta"][-1]) < 1e-4


def _final_state(n_substeps, dt=0.02, t_end=1.0):
    model = QuadrotorModel(
        z0=5.0,
        phi0=0.3,
        theta0=-0.2,
        psi0=0.5,
        n_substeps=n_substeps,
        w1=W_HOVER - 30,
        w2=W_HOVER + 10,
        w3=W_HOVER + 25,
        w4=W_HOVER - 5,
    )
    model.initialize()
    for k in range(round(t_end / dt)):
        model.step(k * dt, dt)
    return np.array(model._state)


def test_rk4_error_falls_sixteen_fold_when_the_step_halves():
    reference = _final_state(256)
    coarse = np.linalg.norm(_final_state(1) - reference)
    fine = np.linalg.norm(_final_state(2) - reference)
    assert 13.0 < coarse / fine < 19.0, coarse / fine


def test_angular_momentum_about_z_is_conserved_without_torques():
    """Torque-free spin with friction and gyroscopic terms off: J Omega is conserved."""
    model = QuadrotorModel(z0=50.0, Jr=0.0, kfax=0.0, kfay=0.0, kfaz=0.0)
    model.initialize()
    model._state = (*model._state[:9], 1.0, -2.0, 3.0)  # a tuple: set whole
    inertia = np.diag([model.Ixx, model.Iyy, model.Izz])

    def world_momentum():
        phi, theta, psi = model._state[6:9]
        cx, sx, cy, sy, cz, sz = (
            math.cos(phi),
            math.sin(phi),
            math.cos(theta),
            math.sin(theta),
            math.cos(psi),
            math.sin(psi),
        )
        rotation = (
            np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
            @ np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
            @ np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
        )
        return rotation @ inertia @ np.array(model._state[9:12])

    before = world_momentum()
    for k in range(200):  # 0.2 s, away from the Euler singularity
        model.step(k * 1e-3, 1e-3)
    assert np.allclose(world_momentum(), before, atol=1e-9)


NOISE = {
    "gps_pos_noise": 0.02,
    "gps_vel_noise": 0.01,
    "imu_att_noise": 1e-3,
    "imu_rate_noise": 1e-3,
    "alt_noise": 0.01,
}
SENSED = ["gps_x", "gps_vz", "imu_phi", "imu_r", "alt", "x", "vz", "phi", "r", "z"]


def _noisy(fmu, **values):
    return simulate_single(
        fmu("Quadrotor"),
        stop_time=0.05,
        step=1e-3,
        start_values={"z0": 1.0, **values},
        inputs=rotors(W_HOVER, W_HOVER, W_HOVER, W_HOVER),
        outputs=SENSED,
    )


def test_seeded_sensor_noise(fmu):
    a = _noisy(fmu, seed=1, **NOISE)
    b = _noisy(fmu, seed=1, **NOISE)
    c = _noisy(fmu, seed=2, **NOISE)
    exact = _noisy(fmu, seed=1)
    assert np.array_equal(a, b)
    assert not np.array_equal(a["gps_x"], c["gps_x"])
    assert np.std(a["gps_x"] - a["x"]) == pytest.approx(0.02, rel=0.5)
    for sensor, truth in [
        ("gps_x", "x"),
        ("gps_vz", "vz"),
        ("imu_phi", "phi"),
        ("imu_r", "r"),
        ("alt", "z"),
    ]:
        assert np.array_equal(exact[sensor], exact[truth])


@pytest.mark.parametrize(
    "name, value", [("m", -1.0), ("Ixx", 0.0), ("w_min", 400.0), ("gps_pos_noise", -0.1)]
)
def test_bad_parameter_fails_initialization_naming_it(fmu, name, value):
    with pytest.raises(SlaveError) as error:
        simulate_single(fmu("Quadrotor"), stop_time=0.01, start_values={name: value})
    assert "ExitInitializationMode" in str(error.value)
    assert f"parameter {name}" in str(error.value)


def test_nan_input_fails_the_step_naming_the_input(fmu):
    with pytest.raises(SlaveError) as error:
        simulate_single(fmu("Quadrotor"), stop_time=0.01, inputs={"w1": 200.0, "w2": float("nan")})
    assert "input w2 is nan" in str(error.value)
    assert "discard" in str(error.value)


def test_failures_leave_a_fresh_process_alive(fmu):
    """Bad parameter then NaN input then a normal run, all in one process: no crash."""
    code = f"""
from quadtrack import simulate_single
from orchestrator.errors import SlaveError
fmu = {str(fmu("Quadrotor"))!r}
for kwargs in ({{"start_values": {{"m": -1.0}}}}, {{"inputs": {{"w1": float("nan")}}}}):
    try:
        simulate_single(fmu, stop_time=0.01, **kwargs)
    except SlaveError as error:
        print("caught", error)
print("z", simulate_single(fmu, stop_time=0.01, outputs=["z"])["z"][-1])
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.count("caught") == 2 and "z " in done.stdout


def test_the_default_motors_lag_by_30_ms_and_the_rotor_limits_bound_the_thrust(fmu):
    """A step command from rest at 1 ms: w_actual = w_cmd (1 - exp(-(t - 1 ms) / 0.03)) (the
    first-order lag, solved exactly), through FMI; a command beyond w_max is clipped to it,
    and the thrust to 4 b w_max^2 = 12.8 N."""
    result = simulate_single(
        fmu("Quadrotor"), stop_time=0.2, step=1e-3, start_values={"z0": 0.0},
        inputs=lambda t: rotors(*((200.0, 200.0, 200.0, 400.0) if t > 5e-4 else (0.0,) * 4)),
        outputs=["w1_actual", "w4_actual", "U1"],
    )  # fmt: skip
    t = np.maximum(result["time"] - 1e-3, 0.0)
    np.testing.assert_allclose(result["w1_actual"], 200.0 * -np.expm1(-t / 0.03), rtol=1e-12)
    np.testing.assert_allclose(result["w4_actual"], 320.0 * -np.expm1(-t / 0.03), rtol=1e-12)
    full = simulate_single(fmu("Quadrotor"), stop_time=0.5, step=1e-3, start_values={"z0": 0.0},
                           inputs=rotors(1e3, 1e3, 1e3, 1e3), outputs=["U1"])  # fmt: skip
    assert full["U1"][-1] == pytest.approx(4 * 3.13e-5 * 320.0**2, rel=1e-6)
