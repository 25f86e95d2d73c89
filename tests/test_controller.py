"""SlidingModeController: mixing against the plant's eq (3), signs, closed loops with the
Quadrotor (in-process and through FMI), robustness to a 15 % model mismatch, chattering."""

import math
import random

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from fmus.controller import SlidingModeControllerModel, mix, sat
from fmus.model import ModelError
from fmus.quadrotor import QuadrotorModel
from orchestrator.errors import SlaveError
from orchestrator.fmi.slave import Slave
from quadtrack import simulate_single
from tests.helpers.closed_loop import REALISTIC
from tests.helpers.closed_loop import closed_loop as run_closed_loop

M, G, B, L, D = 0.65, 9.81, 3.13e-5, 0.23, 7.5e-7
W_HOVER = math.sqrt(M * G / (4 * B))
LOOPS = ("x", "y", "z", "phi", "theta", "psi")


def closed_loop(seconds, target, **kwargs):
    """The shared closed-loop bench (tests/closed_loop.py) with this controller."""
    return run_closed_loop(SlidingModeControllerModel, seconds, target, **kwargs)


# -- pure pieces ----------------------------------------------------------------------------


def test_sat_is_sign_for_zero_boundary_layer():
    assert sat(0.05, 0.1) == pytest.approx(0.5)
    assert sat(3.0, 0.1) == 1.0 and sat(-3.0, 0.1) == -1.0
    assert sat(1e-9, 0.0) == 1.0 and sat(-1e-9, 0.0) == -1.0 and sat(0.0, 0.0) == 0.0


def test_mixing_inverts_the_plants_eq3_when_feasible():
    plant = QuadrotorModel()
    rng = random.Random(3)
    for _ in range(200):
        w = [rng.uniform(120.0, 300.0) for _ in range(4)]
        U1, U2, U3, U4, _ = plant.wrenches(*w)  # the plant's own eq (3): independent
        out = mix(U1, U2, U3, U4, B, L, D, 0.0, 320.0)
        assert out[:4] == pytest.approx(w, rel=1e-9)
        assert out[4:] == pytest.approx((U1, U2, U3, U4), rel=1e-9, abs=1e-12)


def test_mixing_priorities_attitude_then_thrust_then_yaw():
    hover = M * G
    # an impossible yaw demand: roll, pitch and thrust kept, yaw reduced, rotors in range
    w1, w2, w3, w4, U1, U2, U3, U4 = mix(hover, 0.05, -0.03, 10.0, B, L, D, 0.0, 320.0)
    assert (U1, U2, U3) == pytest.approx((hover, 0.05, -0.03), rel=1e-9)
    assert 0 < U4 < 10.0
    assert all(0.0 <= w <= 320.0 for w in (w1, w2, w3, w4))
    # full thrust with a roll demand: roll kept, thrust reduced just enough
    out = mix(4 * B * 320.0**2, 0.2, 0.0, 0.0, B, L, D, 0.0, 320.0)
    assert out[5] == pytest.approx(0.2, rel=1e-9)
    assert out[4] == pytest.approx(4 * B * 320.0**2 - 0.2 / L, rel=1e-9)
    assert max(out[:4]) == pytest.approx(320.0)
    # an impossible roll demand is cut to the largest torque the rotors can give
    out = mix(hover, 100.0, 0.0, 0.0, B, L, D, 0.0, 320.0)
    assert out[5] == pytest.approx(L * B * 320.0**2)


def test_hover_outputs_and_signs_of_the_references():
    c = SlidingModeControllerModel()
    c.initialize()
    assert [c.w1, c.w2, c.w3, c.w4] == pytest.approx([W_HOVER] * 4)
    assert c.U1 == pytest.approx(M * G)
    # target ahead (+x) at psi = 0: pitch forward (theta > 0 tilts the thrust to +x, eq 8)
    c.ex = 1.0
    c.step(0.0, 1e-3)
    assert c.theta_ref > 0 and c.phi_ref == pytest.approx(0.0, abs=1e-12)
    assert c.U3 > 0  # pitch torque towards the reference
    # target to the left (+y): uy > 0 needs phi < 0 (eq 8: uy = -sin(phi) at psi = 0)
    c.ex, c.ey = 0.0, 1.0
    c.step(0.0, 1e-3)
    assert c.phi_ref < 0 and c.U2 < 0
    # the tilt limit holds and keeps the direction
    c.ex, c.ey = 100.0, 100.0
    c.step(0.0, 1e-3)
    assert math.acos(math.cos(c.phi_ref) * math.cos(c.theta_ref)) <= 0.35 + 1e-9  # tilt
    assert c.theta_ref == pytest.approx(-c.phi_ref, rel=0.05)
    # yaw: psi_d above psi gives a positive yaw torque; the error is wrapped
    c.ex = c.ey = 0.0
    c.psi_d, c.psi = 0.3, 0.0
    c.step(0.0, 1e-3)
    assert c.U4 > 0 and c.S_psi > 0
    c.psi_d, c.psi = math.pi - 0.1, -math.pi + 0.1  # 0.2 rad apart the short way: negative
    c.step(0.0, 1e-3)
    assert c.S_psi < 0


def test_bad_parameters_are_refused():
    with pytest.raises(ModelError, match="lambda_z"):
        SlidingModeControllerModel(lambda_z=0.0).initialize()
    with pytest.raises(ModelError, match="Phi_phi"):
        SlidingModeControllerModel(Phi_phi=-0.1).initialize()
    with pytest.raises(ModelError, match="w_max"):
        SlidingModeControllerModel(w_min=300.0, w_max=200.0).initialize()


# -- closed loops (in-process) ----------------------------------------------------------------


def test_take_off_and_hold_5m_within_2cm_after_10s():
    rows = closed_loop(15.0, (0.0, 0.0, 5.0))
    late = rows[rows[:, 0] >= 10.0]
    error = np.max(np.abs(late[:, 3] - 5.0))
    print(f"\ntake-off: max |z - 5| after 10 s = {error * 100:.4f} cm")
    assert error < 0.02
    assert np.max(rows[:, 3]) < 5.0 * 1.05


def test_horizontal_step_of_5m_overshoots_at_most_10_percent():
    rows = closed_loop(15.0, (5.0, 0.0, 5.0), plant={"z0": 5.0})
    overshoot = (np.max(rows[:, 1]) - 5.0) / 5.0
    print(f"\n5 m step: overshoot {100 * max(overshoot, 0):.3f} %, x(15 s) = {rows[-1, 1]:.4f}")
    assert overshoot <= 0.10
    assert abs(rows[-1, 1] - 5.0) < 0.02
    assert np.max(np.abs(rows[:, 3] - 5.0)) < 0.3  # altitude kept during the manoeuvre


def test_yaw_holds_at_psi_d():
    rows = closed_loop(8.0, (0.0, 0.0, 5.0), plant={"z0": 5.0}, psi_d=0.5)
    late = rows[rows[:, 0] >= 4.0]
    assert np.max(np.abs(late[:, 4] - 0.5)) < 1e-3
    # and while translating with a heading: position still converges (eq 11 at psi)
    rows = closed_loop(15.0, (3.0, -2.0, 5.0), plant={"z0": 5.0, "psi0": 1.0}, psi_d=1.0)
    assert rows[-1, 1:4] == pytest.approx((3.0, -2.0, 5.0), abs=0.02)
    assert np.max(np.abs(rows[:, 4] - 1.0)) < 0.01


@pytest.mark.parametrize("factor", [1.15, 0.85])
def test_holds_within_5cm_with_the_plant_15_percent_off(factor):
    plant = {
        "m": M * factor,
        "Ixx": 7.5e-3 * factor,
        "Iyy": 7.5e-3 * factor,
        "Izz": 1.3e-2 * factor,
    }
    rows = closed_loop(15.0, (1.0, -1.0, 5.0), plant=plant)
    late = rows[rows[:, 0] >= 10.0]
    error = np.max(np.hypot(np.hypot(late[:, 1] - 1.0, late[:, 2] + 1.0), late[:, 3] - 5.0))
    print(f"\nplant mass and inertia x{factor}: max position error after 10 s {error:.4f} m")
    assert error < 0.05


def test_sign_chatters_at_least_5x_more_than_sat():
    """Fig. 7 vs Fig. 8: total variation of U2..U4 over a 10 s hover with IMU noise."""
    noise = {"z0": 5.0, "imu_att_noise": 1e-3, "imu_rate_noise": 5e-3, "seed": 1}
    sign = {f"Phi_{loop}": 0.0 for loop in LOOPS}

    def total_variation(rows):
        return float(np.sum(np.abs(np.diff(rows[:, 5:8], axis=0))))

    tv_sign = total_variation(closed_loop(10.0, (0.0, 0.0, 5.0), plant=noise, controller=sign))
    tv_sat = total_variation(closed_loop(10.0, (0.0, 0.0, 5.0), plant=noise))
    ratio = tv_sign / tv_sat
    print(f"\nchattering: TV(U2..U4) sign {tv_sign:.1f}, sat {tv_sat:.1f}, ratio {ratio:.1f}x")
    assert ratio >= 5.0


# -- through FMI --------------------------------------------------------------------------------


def test_fmu_validates(fmu):
    assert validate_fmu(str(fmu("SlidingModeController"))) == []


def test_fmu_extreme_inputs_give_finite_rotor_speeds_in_limits(fmu):
    rng = random.Random(7)
    names = "ex ey ez dex dey dez psi_d phi theta psi p q r vx vy vz".split()
    scale = {"phi": 1.4, "theta": 1.4, "psi": 10.0, "psi_d": 10.0}

    def inputs(t):
        return {n: rng.uniform(-1, 1) * scale.get(n, 1e4) for n in names}

    outs = ["w1", "w2", "w3", "w4", "U1", "U2", "U3", "U4", "phi_ref", "theta_ref"]
    res = simulate_single(fmu("SlidingModeController"), 0.2, inputs=inputs, outputs=outs)
    for name in outs:
        assert np.all(np.isfinite(res[name])), name
    for w in ("w1", "w2", "w3", "w4"):
        assert np.all((res[w] >= 0.0) & (res[w] <= 320.0 + 1e-9))
    assert np.all(np.abs(res["phi_ref"]) <= 0.35 + 1e-9)


@pytest.mark.parametrize("model", ["SlidingModeController", "PidController"])
def test_fmu_total_variation_is_the_sum_of_every_steps_torque_change(fmu, model):
    """The chattering's running sums (U?_total_variation, docs/metrics.md) against the total
    variation of the torques recorded after every 1 ms step, through FMI; a 10 ms recording
    of the same torques misses most of it (the reason the sums are computed inside)."""
    rng = random.Random(3)

    def inputs(t):  # noisy attitude and rates about hover: the sat law's boundary layer
        return {"ez": 0.01 * rng.gauss(0, 1), "phi": 0.002 * rng.gauss(0, 1),
                "theta": 0.002 * rng.gauss(0, 1), "p": 0.01 * rng.gauss(0, 1),
                "q": 0.01 * rng.gauss(0, 1), "r": 0.01 * rng.gauss(0, 1)}  # fmt: skip

    torques = ["U2", "U3", "U4"]
    sums = [f"{u}_total_variation" for u in torques]
    res = simulate_single(fmu(model), 0.5, inputs=inputs, outputs=torques + sums)
    for u, running in zip(torques, sums):
        steps = np.abs(np.diff(res[u]))
        assert res[running][0] == 0.0 and steps.sum() > 0.0
        np.testing.assert_allclose(res[running][1:], np.cumsum(steps), rtol=1e-12, atol=1e-15)
        assert np.abs(np.diff(res[u][::10])).sum() < 0.6 * steps.sum()


def test_fmu_nan_input_fails_the_step_with_a_clear_message(fmu):
    def inputs(t):
        return {"ez": float("nan") if t >= 0.005 else 0.0}

    with pytest.raises(SlaveError, match=r"input ez is nan"):
        simulate_single(fmu("SlidingModeController"), 0.01, inputs=inputs, outputs=["w1"])


def test_closed_loop_through_the_fmus_matches_in_process(fmu):
    """Quadrotor FMU + SlidingModeController FMU in a hand-written 1 ms loop (take-off)."""
    plant = Slave("plant", fmu("Quadrotor"))
    ctl = Slave("ctl", fmu("SlidingModeController"))
    sensors = "gps_x gps_y gps_z gps_vx gps_vy gps_vz imu_phi imu_theta imu_psi".split()
    sensors += "imu_p imu_q imu_r".split()
    target = (0.0, 0.0, 5.0)

    def controller_inputs(y):
        return {
            "ex": target[0] - y["gps_x"],
            "ey": target[1] - y["gps_y"],
            "ez": target[2] - y["gps_z"],
            "dex": -y["gps_vx"],
            "dey": -y["gps_vy"],
            "dez": -y["gps_vz"],
            "psi_d": 0.0,
            "phi": y["imu_phi"],
            "theta": y["imu_theta"],
            "psi": y["imu_psi"],
            "p": y["imu_p"],
            "q": y["imu_q"],
            "r": y["imu_r"],
            "vx": y["gps_vx"],
            "vy": y["gps_vy"],
            "vz": y["gps_vz"],
        }

    dt, n = 1e-3, 3000
    z = []
    for s in (plant, ctl):
        s.instantiate()
        s.setup(0.0, n * dt)
        s.enter_initialization()
    plant.exit_initialization()
    y = plant.get_values(sensors + ["z"])
    ctl.set_values(controller_inputs(y))
    ctl.exit_initialization()
    try:
        for k in range(n):
            t = k * dt
            ctl.set_values(controller_inputs(y))
            ctl.do_step(t, dt)
            plant.set_values(ctl.get_values(["w1", "w2", "w3", "w4"]))
            plant.do_step(t, dt)
            y = plant.get_values(sensors + ["z"])
            z.append(y["z"])
    finally:
        for s in (plant, ctl):
            s.terminate()
            s.free()
    reference = closed_loop(n * dt, target, plant=REALISTIC)  # the FMUs' defaults
    assert np.max(np.abs(np.array(z) - reference[:, 3])) < 1e-9
    assert z[-1] > 3.0


def test_the_realistic_airframe_hovers_and_steps():
    """The Quadrotor's defaults (30 ms motor lag, 0.2 N.s/m of rotor drag on the
    air-relative velocity) with the controller's nominal model the same: hover held, a 5 m
    step converges without overshoot beyond 5 %."""
    rows = closed_loop(15.0, (5.0, 0.0, 5.0), plant={"z0": 5.0, **REALISTIC})
    assert rows[:, 1].max() < 5.25 and abs(rows[-1, 1] - 5.0) < 0.02
    assert np.abs(rows[:, 3] - 5.0).max() < 0.05
