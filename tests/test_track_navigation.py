"""GPS-free tracking (fmus/track_navigation.py, MissionGuidance track_nav 1): nothing in
track reads the GPS (through FMI and pure), the filters' estimates with scripted inputs, and
in closed loop the feedforward of the target's acceleration removes the SMC's lag on a turning
target."""

import math

import numpy as np
import pytest

from fmus.controller import SlidingModeControllerModel
from fmus.guidance import LOST, SEARCH, TRACK, MissionGuidanceModel
from fmus.model import ModelError
from fmus.quadrotor import QuadrotorModel
from quadtrack import simulate_single

G = 9.81
TRACKED = ["phase", "ex", "ey", "ez", "dex", "dey", "dez", "ddx_d", "ddy_d", "ddz_d",
           "x_ref", "y_ref", "z_ref", "nav_vx", "nav_vy", "nav_vz"]  # fmt: skip
START = {"track_nav": 1, "track_mode": 1, "track_start_time": 1.0, "e_h_ramp": 0.0}
A_T = 0.1  # the scripted target's acceleration along x [m/s2]


def scripted(garbage_from):
    """The UAV hovers at 5 m over (8, 7); the target 0.2 m ahead accelerates at A_T along x;
    the vision sees it at 30 frames/s. GPS sane, or garbage from ``garbage_from`` on."""

    def inputs(t):
        frame = int(t * 30.0)
        tf = frame / 30.0
        gps = {"x": 8.0, "y": 7.0, "z": 5.0, "vx": 0.0, "vy": 0.0, "vz": 0.0}
        if t >= garbage_from:
            gps = {k: 1e3 * math.sin(1e4 * t + i) for i, k in enumerate(gps)}
        return {
            **gps, "visible": True, "in_cca": True, "vis_valid": True, "r_cca": 2.4,
            "vis_frame": frame, "vis_ex": 0.2 + 0.5 * A_T * tf * tf, "vis_ey": -0.5,
            "vis_ez": -0.3, "vis_dex": A_T * tf, "alt": 5.0, "acc_z": G,
        }  # fmt: skip

    return inputs


@pytest.mark.parametrize("model", [0, 1])  # the one filter, the IMM (kf_target_model)
def test_through_fmi_garbage_gps_from_the_start_of_track_changes_no_output(fmu, model):
    """Garbage GPS from the very step that enters track: every output identical; the target's
    estimates (either tracker) those of the scripted target."""
    start = {**START, "kf_target_model": model}
    runs = [
        simulate_single(
            fmu("MissionGuidance"), 4.0, inputs=scripted(after), outputs=TRACKED, start_values=start
        )  # fmt: skip
        for after in (math.inf, 0.999)
    ]
    assert np.array_equal(runs[0], runs[1])
    track = runs[0][runs[0]["phase"] == TRACK]
    assert track["time"][0] == pytest.approx(1.0)
    late = track[track["time"] > 3.5]
    # the filters: e and a_t of the scripted target, the altitude rate 0, the fix kept
    assert np.allclose(late["ddx_d"], A_T, atol=0.02) and np.allclose(late["ddy_d"], 0, atol=0.01)
    assert np.allclose(late["ex"], 0.2 + 0.5 * A_T * late["time"] ** 2, atol=0.01)
    assert np.allclose(late["dex"], A_T * late["time"], atol=0.02)
    assert np.allclose(late["dez"], 0.0, atol=0.01) and np.allclose(late["x_ref"] - 8, late["ex"])


GPS = ("x", "y", "z", "vx", "vy", "vz")


class NoGps(MissionGuidanceModel):
    """The pure model with GPS attributes that raise when read in track or lost."""

    def __getattribute__(self, name):
        if name in GPS and object.__getattribute__(self, "phase") in (TRACK, LOST):
            raise AssertionError(f"GPS input {name} read in phase {self.phase}")
        return object.__getattribute__(self, name)


def _run_no_gps(inputs, seconds, **start):
    model = NoGps(**START, **start)
    for name, value in inputs(0.0).items():
        setattr(model, name, value)
    model.initialize()
    phases = []
    for k in range(int(seconds * 1000)):
        t = k * 1e-3
        for name, value in inputs(t).items():
            if model.phase not in (TRACK, LOST) or name not in GPS:
                object.__setattr__(model, name, value)
        model.step(t, 1e-3)
        phases.append((model.phase, model.ex, model.ey, model.ez, model.dex))
    return model, phases


def test_pure_model_reads_no_gps_in_track():
    model, _ = _run_no_gps(scripted(math.inf), 3.0)
    assert model.phase == TRACK


def test_the_imm_through_fmi_is_the_pure_models_to_the_bit(fmu):
    """kf_target_model 1: the FMU's outputs are the pure model's (the same floats in the same
    order), and differ from the one filter's."""
    start = {**START, "kf_target_model": 1}
    fmi = simulate_single(fmu("MissionGuidance"), 2.0, inputs=scripted(math.inf),
                          outputs=TRACKED, start_values=start)  # fmt: skip
    model = MissionGuidanceModel(**start)
    inputs = scripted(math.inf)
    for name, value in inputs(0.0).items():
        setattr(model, name, value)
    model.initialize()
    for k in range(1, fmi.size):
        t = (k - 1) * 1e-3
        for name, value in inputs(t).items():
            setattr(model, name, value)
        model.step(t, 1e-3)
        assert all(getattr(model, n) == fmi[n][k] for n in TRACKED), fmi["time"][k]
    single = simulate_single(fmu("MissionGuidance"), 2.0, inputs=scripted(math.inf),
                             outputs=TRACKED, start_values=START)  # fmt: skip
    assert not np.array_equal(single["ddx_d"], fmi["ddx_d"])


def test_a_bad_target_filter_is_refused_naming_it():
    with pytest.raises(ModelError, match="parameter kf_target_model = 2: expected 0 or 1"):
        MissionGuidanceModel(**{**START, "kf_target_model": 2, "track_nav": 0}).initialize()
    with pytest.raises(ModelError, match="parameter imm_time_quiet"):
        MissionGuidanceModel(**{**START, "imm_time_quiet": 0.0}).initialize()


def test_pure_model_holds_a_lost_target_without_gps():
    """The target vanishes at 2 s: TRACK for lost_time (0.5 s), then LOST, held on the
    navigation (no GPS read) for lost_hold_time (3 s); a hovering UAV (accelerometer g) is
    held where it was: errors 0. The search that follows flies on GPS again."""
    seen = scripted(math.inf)

    def inputs(t):
        values = seen(t)
        if t >= 2.0:
            values.update(visible=False, in_cca=False, vis_valid=False)
        return values

    model, phases = _run_no_gps(inputs, 6.0)
    lost = [p for p in phases if p[0] == LOST]
    assert len(lost) == pytest.approx(3000, abs=2)  # 2.5 s to 5.5 s
    assert all(abs(e) < 1e-9 for p in lost for e in p[1:])
    assert model.phase == SEARCH


def _turning_target(feedforward: bool, seconds=15.0, dt=1e-3):
    """Plant and SMC (defaults) tracking a target on a 6 m circle at 1.2 m/s (0.24 m/s2),
    errors from the truth; x_d'' = the target's acceleration or 0 (the printed law).
    Returns the horizontal errors over the last 3 s."""
    radius, omega = 6.0, 0.2
    plant = QuadrotorModel(z0=5.0, x0=radius)
    plant.initialize()
    control = SlidingModeControllerModel()
    errors = []
    for k in range(int(seconds / dt) + 1):
        t = k * dt
        c, s = math.cos(omega * t), math.sin(omega * t)
        xt, yt = radius * c, radius * s
        control.ex, control.ey, control.ez = xt - plant.x, yt - plant.y, 5.0 - plant.z
        control.dex = -radius * omega * s - plant.vx
        control.dey = radius * omega * c - plant.vy
        control.dez = -plant.vz
        control.phi, control.theta, control.psi = plant.phi, plant.theta, plant.psi
        control.p, control.q, control.r = plant.p, plant.q, plant.r
        control.vx, control.vy, control.vz = plant.vx, plant.vy, plant.vz
        if feedforward:
            control.ddx_d, control.ddy_d = -omega * omega * xt, -omega * omega * yt
        if k == 0:
            control.initialize()
            continue
        control.step(t - dt, dt)
        plant.w1, plant.w2, plant.w3, plant.w4 = control.w1, control.w2, control.w3, control.w4
        plant.step(t - dt, dt)
        if t > seconds - 3.0:
            errors.append(math.hypot(xt - plant.x, yt - plant.y))
    return np.array(errors)


def test_the_feedforward_removes_the_lag_on_a_turning_target():
    """The printed law lags by about a_t / (lambda (K/Phi + q)) = 0.24 / 3 = 0.08 m; with the
    target's acceleration fed forward (x_d'' of eq 22) the lag is gone."""
    lag = _turning_target(False)
    fed = _turning_target(True)
    assert np.mean(lag) == pytest.approx(0.08, rel=0.15)
    assert np.max(fed) < 0.1 * np.mean(lag)


def test_a_target_seen_again_is_tracked_again_without_gps():
    """Lost from 2 s to 4 s: back to TRACK on the navigation's own fix (no GPS read), the
    reference where the target is: the hover position (8, 7) plus the visual error."""
    seen = scripted(math.inf)

    def inputs(t):
        values = seen(t)
        if 2.0 <= t < 4.0:
            values.update(visible=False, in_cca=False, vis_valid=False)
        return values

    model, phases = _run_no_gps(inputs, 5.0)
    assert LOST in [p[0] for p in phases] and model.phase == TRACK
    assert model.x_ref == pytest.approx(8.0 + model.ex, abs=1e-6)
    assert model.y_ref == pytest.approx(7.0 + model.ey, abs=1e-6)


def _pure_run(inputs, seconds, **start):
    model = MissionGuidanceModel(**{**START, **start})
    for name, value in inputs(0.0).items():
        setattr(model, name, value)
    model.initialize()
    rows = []
    for k in range(int(seconds * 1000)):
        for name, value in inputs(k * 1e-3).items():
            setattr(model, name, value)
        model.step(k * 1e-3, 1e-3)
        rows.append(tuple(getattr(model, n) for n in TRACKED))
    return rows


@pytest.mark.parametrize("model", [0, 1])
def test_the_visual_noise_grows_with_the_height(model):
    """kf_pos_noise_angle: at the altitude filter's 5 m the filters are updated with the
    standard deviation hypot(kf_pos_noise, angle 5 m): the same outputs, to the bit, as with
    that standard deviation given as kf_pos_noise; other outputs than without it."""
    angle = 0.004
    scaled = _pure_run(scripted(math.inf), 2.0, kf_target_model=model, kf_pos_noise_angle=angle)
    given = _pure_run(scripted(math.inf), 2.0, kf_target_model=model,
                      kf_pos_noise=math.hypot(0.01, angle * 5.0))  # fmt: skip
    assert scaled == given
    assert scaled != _pure_run(scripted(math.inf), 2.0, kf_target_model=model)


@pytest.mark.parametrize("model", [0, 1])
def test_the_low_pass_of_the_rate_and_the_feedforward_is_a_first_order_filter(model):
    """kf_output_tau: the dex and ddx_d the controller gets are the unfiltered run's (the
    filters themselves are the same) through scipy's lfilter of the exact first-order
    low-pass, from the first estimate on; ex is untouched."""
    from scipy.signal import lfilter

    tau = 0.04
    raw = np.array(_pure_run(scripted(math.inf), 2.5, kf_target_model=model))
    low = np.array(_pure_run(scripted(math.inf), 2.5, kf_target_model=model,
                             kf_output_tau=tau))  # fmt: skip
    track = raw[:, TRACKED.index("phase")] == TRACK
    k = -math.expm1(-1e-3 / tau)
    for name in ("dex", "ddx_d", "dey"):
        x = raw[track, TRACKED.index(name)]
        expected, _ = lfilter([k], [1.0, k - 1.0], x[1:], zi=[(1.0 - k) * x[0]])
        np.testing.assert_allclose(low[track, TRACKED.index(name)][1:], expected, atol=1e-12)
    assert np.array_equal(low[:, TRACKED.index("ex")], raw[:, TRACKED.index("ex")])
    assert not np.array_equal(low[:, TRACKED.index("ddx_d")], raw[:, TRACKED.index("ddx_d")])
