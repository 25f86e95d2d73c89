"""Tests of estimators.vision.equations, .pipeline, .optic_flow and the VisionEstimator FMU.

The pixel inputs are made by an independent projection written here with numpy: the target's
vertices in the inertial frame, the camera 5 cm below the centre of mass, ``p_cam = C R^T
(P - O)``, ``u = kx f X/Z + u0``, ``n = ky f Y/Z + n0``. Truths are taken from the geometry,
velocities by central differences of the camera origin.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from estimators.vision.equations import (
    CameraIntrinsics,
    VisionError,
    VisionParameters,
    camera_to_com,
    image_jacobian,
    relative_height,
    reproject_virtual,
    velocity_errors,
    virtual_rotation,
)
from estimators.vision.optic_flow import FeatureFlowKalman, finite_difference_flow
from estimators.vision.pipeline import VisionPipeline, estimate_position
from orchestrator.errors import SlaveError
from quadtrack import simulate_single
from tests.helpers.geometry import Rx, Ry, Rz

CAM = CameraIntrinsics()
FPX = 500.0  # kx f
S = 0.2
C = np.diag([1.0, -1.0, -1.0])
DEG = math.pi / 180.0


# -- independent geometry -----------------------------------------------------------------------


def body_to_inertial(att):
    phi, theta, psi = att
    return Rz(psi) @ Ry(theta) @ Rx(phi)


def camera_origin(p, att):
    return np.asarray(p, float) + body_to_inertial(att) @ np.array([0.0, 0.0, -0.05])


def vertices(pt, psit, s=S):
    local = np.array([[s, s, 0.0], [-s, s, 0.0], [-s, -s, 0.0], [s, -s, 0.0]])
    return np.asarray(pt, float) + local @ Rz(psit).T


def project(p, att, pt, psit, s=S):
    """Pixels (u, n) of the four vertices seen from a UAV at p with attitude att."""
    R = body_to_inertial(att)
    O = camera_origin(p, att)
    pc = (C @ R.T @ (vertices(pt, psit, s) - O).T).T
    return FPX * pc[:, 0] / pc[:, 2] + 320.0, FPX * pc[:, 1] / pc[:, 2] + 240.0


def virtual_pixels(p, att, pt, psit, s=S):
    """Virtual-camera pixels straight from the geometry: P_v = C Rz(psi)^T (P - O)."""
    O = camera_origin(p, att)
    pv = (C @ Rz(att[2]).T @ (vertices(pt, psit, s) - O).T).T
    return FPX * pv[:, 0] / pv[:, 2] + 320.0, FPX * pv[:, 1] / pv[:, 2] + 240.0


def in_view(u, n, margin=2.0):
    return bool(
        np.all(u > margin)
        and np.all(u < 640 - margin)
        and np.all(n > margin)
        and np.all(n < 480 - margin)
    )


class Scenario:
    """UAV and target moving with constant velocities, attitude oscillating, yaw rate."""

    def __init__(self, p0, v, att0, att_amp, psi_dot, pt0, vt, psit=0.3, circle=None):
        self.p0, self.v = np.array(p0, float), np.array(v, float)
        self.att0, self.att_amp = np.array(att0, float), np.array(att_amp, float)
        self.psi_dot = psi_dot
        self.pt0, self.vt, self.psit = np.array(pt0, float), np.array(vt, float), psit
        self.circle = circle  # (radius, speed): target on a circle about pt0

    def uav(self, t):
        w = 2 * math.pi * 0.5
        att = self.att0 + self.att_amp * math.sin(w * t)
        att[2] = self.att0[2] + self.psi_dot * t
        return self.p0 + self.v * t, att

    def target(self, t):
        if self.circle:
            r, speed = self.circle
            a = speed / r * t
            return self.pt0 + r * np.array([math.cos(a), math.sin(a), 0.0])
        return self.pt0 + self.vt * t

    def pixels(self, t):
        p, att = self.uav(t)
        return project(p, att, self.target(t), self.psit)

    def errors(self, t, h=1e-5):
        """True (ex, ey, z_rel) and (dex, dey, dez) of the camera origin."""
        p, att = self.uav(t)
        O = camera_origin(p, att)
        pt = self.target(t)
        rel = lambda tt: self.target(tt) - camera_origin(*self.uav(tt))  # noqa: E731
        drel = (rel(t + h) - rel(t - h)) / (2 * h)
        return (pt[0] - O[0], pt[1] - O[1], O[2] - pt[2]), drel

    def yaw_rate(self, t):
        return self.psi_dot


def run_pipeline(scn, duration, fps=30.0, noise=0.0, seed=0, **kwargs):
    """Run VisionPipeline over the scenario; returns rows (t, estimate, truth at t, at t-dt/2)."""
    rng = np.random.default_rng(seed)
    pipe = VisionPipeline(CAM, VisionParameters(**kwargs))
    rows = []
    for k in range(int(round(duration * fps)) + 1):
        t = k / fps
        u, n = scn.pixels(t)
        if noise:
            u = u + rng.normal(0.0, noise, 4)
            n = n + rng.normal(0.0, noise, 4)
        _, att = scn.uav(t)
        est = pipe.process(t, u, n, True, att[0], att[1], att[2], scn.yaw_rate(t))
        rows.append((t, est, scn.errors(t), scn.errors(t - 0.5 / fps)))
    return rows


POSES = [
    # UAV position, attitude (phi, theta, psi), target position, target yaw
    ((0.0, 0.0, 5.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0),
    ((1.0, 2.0, 5.0), (0.2, -0.25, 1.2), (1.5, 1.0, 0.0), 0.4),
    ((3.0, -1.0, 8.0), (20 * DEG, 20 * DEG, -2.0), (4.0, -1.5, 0.3), -0.7),
    ((-2.0, 4.0, 12.0), (-20 * DEG, 20 * DEG, 3.0), (-3.5, 5.0, 0.0), 2.0),
    ((0.0, 0.0, 20.0), (-20 * DEG, -20 * DEG, 0.5), (2.0, -6.0, 0.0), 1.0),
]


# -- virtual camera, position, height ---------------------------------------------------------


def test_virtual_rotation_is_C_RzT_R_C():
    for phi, theta, psi in [(0.3, -0.2, 1.0), (-0.35, 0.35, -2.5), (0.0, 0.1, 0.0)]:
        expected = C @ Rz(psi).T @ body_to_inertial((phi, theta, psi)) @ C
        assert np.allclose(virtual_rotation(phi, theta), expected, atol=1e-14)


@pytest.mark.parametrize("p, att, pt, psit", POSES)
def test_noise_free_position_and_height_exact(p, att, pt, psit):
    u, n = project(p, att, pt, psit)
    assert in_view(u, n)
    est = estimate_position(u, n, *att, CAM)
    vu, vn = virtual_pixels(p, att, pt, psit)
    assert np.allclose(est.vu, vu, atol=1e-8) and np.allclose(est.vn, vn, atol=1e-8)
    O = camera_origin(p, att)
    assert est.ex == pytest.approx(pt[0] - O[0], abs=1e-6)
    assert est.ey == pytest.approx(pt[1] - O[1], abs=1e-6)
    assert est.z_rel == pytest.approx(O[2] - pt[2], abs=1e-6)
    r_true = FPX * S * math.sqrt(2) / (O[2] - pt[2])
    assert est.r_trg == pytest.approx(r_true, rel=1e-9)
    z_d = FPX * S * math.sqrt(2) / (0.8 * 40.0)  # (eq 42-43): about 4.42 m
    assert est.z_d == pytest.approx(z_d, rel=1e-9)
    assert est.ez == pytest.approx(z_d - (O[2] - pt[2]), abs=1e-6)


def test_eq49_needs_the_virtual_image_at_tilt():
    p, att, pt, psit = POSES[2]
    u, n = project(p, att, pt, psit)
    z_true = camera_origin(p, att)[2] - pt[2]
    vu, vn = reproject_virtual(u, n, att[0], att[1], CAM)
    assert relative_height(vu, vn, 2 * S, CAM) == pytest.approx(z_true, abs=1e-9)
    # the same formula on the real (tilted) pixels is off by centimetres
    assert abs(relative_height(u, n, 2 * S, CAM) - z_true) > 0.05


def test_com_reference_matches_the_centre_of_mass():
    p, att, pt, psit = POSES[3]
    u, n = project(p, att, pt, psit)
    est = estimate_position(u, n, *att, CAM)
    ex, ey, z_rel, z_d = camera_to_com(est.ex, est.ey, est.z_rel, est.z_d, *att, 0.05)
    assert (ex, ey, z_rel) == pytest.approx((pt[0] - p[0], pt[1] - p[1], p[2] - pt[2]), abs=1e-9)
    assert z_d == pytest.approx(est.z_d + 0.05)


# -- Jacobian and velocity errors --------------------------------------------------------------


def test_image_jacobian_against_finite_differences():
    scn = Scenario(
        (0.5, -0.3, 6.0),
        (0.7, -0.4, 0.3),
        (0.15, -0.1, 0.8),
        (0.1, 0.1, 0.0),
        0.6,
        (1.0, 0.5, 0.0),
        (-1.2, 0.8, 0.0),
    )
    for t in (0.0, 0.37, 1.1):
        h = 1e-6
        vp = np.array(virtual_pixels(*scn.uav(t + h), scn.target(t + h), scn.psit))
        vm = np.array(virtual_pixels(*scn.uav(t - h), scn.target(t - h), scn.psit))
        pdot_fd = ((vp - vm) / (2 * h)).T.reshape(-1)  # rows u1, n1, u2, n2, ...
        vu, vn = virtual_pixels(*scn.uav(t), scn.target(t), scn.psit)
        (_, _, z), drel = scn.errors(t)
        psi = scn.uav(t)[1][2]
        dV = C @ Rz(psi).T @ drel  # target minus camera velocity, virtual frame
        A, B = image_jacobian(vu, vn, z, CAM)
        pdot = A @ dV / z + B * scn.psi_dot
        assert np.allclose(pdot, pdot_fd, rtol=1e-6, atol=1e-4)
        dex = velocity_errors(vu, vn, pdot_fd[0::2], pdot_fd[1::2], z, psi, scn.psi_dot, CAM)
        assert np.allclose(dex, drel, atol=1e-6)


MOVING = Scenario(
    (0.0, 0.0, 5.0),
    (0.4, -0.3, 0.2),
    (0.1, -0.1, 0.5),
    (0.1, 0.1, 0.0),
    0.4,
    (-0.4, -0.9, 0.0),
    (1.0, 0.6, 0.0),
)


def test_velocity_errors_from_consecutive_frames_within_1_percent():
    rows = run_pipeline(MOVING, 2.0, flow_method=0)
    assert not rows[0][1].valid and all(r[1].valid for r in rows[1:])
    for _, est, (pos, _), (_, dmid) in rows[1:]:
        # finite differences: the rate at the midpoint of the two frames
        err = np.array([est.dex, est.dey, est.dez]) - dmid
        assert np.linalg.norm(err) <= 0.01 * np.linalg.norm(dmid)
        assert (est.ex, est.ey, est.z_rel) == pytest.approx(pos, abs=1e-6)


def test_kalman_noise_free_converges_to_the_velocity():
    # a large acceleration noise: little lag (the default 30 px/s2 trades lag for smoothing)
    rows = run_pipeline(MOVING, 3.0, flow_method=1, kf_accel_noise=3000.0)
    assert all(r[1].valid for r in rows[1:])
    for _, est, (_, d), _ in rows[30:]:
        err = np.array([est.dex, est.dey, est.dez]) - d
        assert np.linalg.norm(err) <= 0.02 * np.linalg.norm(d)


def test_kalman_halves_the_rms_velocity_error_at_half_pixel_noise():
    scn = Scenario(
        (0.0, 0.0, 5.0),
        (0.0, 0.0, 0.0),
        (0.0, 0.0, 0.0),
        (0.08, 0.08, 0.0),
        0.2,
        (0.0, 0.0, 0.0),
        (0.0, 0.0, 0.0),
        circle=(1.5, 1.0),
    )
    rms = {}
    for method in (0, 1):
        rows = run_pipeline(scn, 20.0, noise=0.5, seed=1, flow_method=method)
        assert all(r[1].valid for r in rows[1:])
        errs = []
        for _, est, (_, d), (_, dmid) in rows[30:]:  # after 1 s
            truth = dmid if method == 0 else d  # each compared at the instant it refers to
            errs.append(np.array([est.dex, est.dey, est.dez]) - truth)
        errs = np.array(errs)
        rms[method] = (
            float(np.sqrt(np.mean(np.sum(errs**2, axis=1)))),  # 3-D
            float(np.sqrt(np.mean(np.sum(errs[:, :2] ** 2, axis=1)))),  # horizontal
            float(np.sqrt(np.mean(errs[:, 2] ** 2))),  # vertical
        )
    print("\nRMS error of (dex, dey, dez), 0.5 px noise, 30 frames/s, 20 s, z = 5 m [m/s]:")
    for label, k in (("3-D", 0), ("horizontal", 1), ("vertical", 2)):
        fd, kf = rms[0][k], rms[1][k]
        print(f"  {label:10s} finite difference {fd:.4f}  Kalman {kf:.4f}  ratio {fd / kf:.1f}")
    for k in range(3):
        assert rms[0][k] >= 2.0 * rms[1][k]


def test_optic_flow_pieces():
    p_mid, p_dot = finite_difference_flow([0.0, 1.0], [1.0, 3.0], 0.5)
    assert np.allclose(p_mid, [0.5, 2.0]) and np.allclose(p_dot, [2.0, 4.0])
    kf = FeatureFlowKalman(2, 0.5, 10.0, 100.0)
    for k in range(60):  # a ramp: the filter locks onto its slope
        pos, vel = kf.update([3.0 * k / 30, -2.0 * k / 30], 1 / 30)
    assert np.allclose(vel, [3.0, -2.0], atol=1e-3)
    with pytest.raises(ValueError):
        FeatureFlowKalman(2, 0.0, 1.0, 1.0)
    with pytest.raises(ValueError):
        finite_difference_flow([0.0], [1.0], 0.0)


# -- property test ----------------------------------------------------------------------------

angle = st.floats(-20 * DEG, 20 * DEG)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(
    x=st.floats(-50, 50),
    y=st.floats(-50, 50),
    z=st.floats(1.0, 30.0),
    phi=angle,
    theta=angle,
    psi=st.floats(-math.pi, math.pi),
    ox=st.floats(-1, 1),
    oy=st.floats(-1, 1),
    psit=st.floats(-math.pi, math.pi),
    vel=st.tuples(*[st.floats(-3, 3)] * 5),
    psi_dot=st.floats(-1, 1),
)
def test_property_noise_free_estimates_match_ground_truth(
    x, y, z, phi, theta, psi, ox, oy, psit, vel, psi_dot
):
    # target offset as a fraction of the footprint, so that it is mostly in view
    pt = np.array([x + ox * 0.4 * z, y + oy * 0.3 * z, 0.0])
    scn = Scenario(
        (x, y, z),
        (vel[0], vel[1], vel[2] * 0.3),
        (phi, theta, psi),
        (0, 0, 0),
        psi_dot,
        pt,
        (vel[3], vel[4], 0.0),
        psit,
    )
    u, n = scn.pixels(0.0)
    assume(in_view(u, n, margin=1.0))
    est = estimate_position(u, n, phi, theta, psi, CAM)
    (ex, ey, z_rel), drel = scn.errors(0.0)
    assert (est.ex, est.ey, est.z_rel) == pytest.approx((ex, ey, z_rel), abs=1e-6)
    # exact optic flow of the virtual features (central differences of the geometry)
    h = 1e-6
    vp = np.array(reproject_virtual(*scn.pixels(h), phi, theta, CAM))
    vm = np.array(reproject_virtual(*scn.pixels(-h), phi, theta, CAM))
    dvu, dvn = (vp - vm) / (2 * h)
    d = velocity_errors(est.vu, est.vn, dvu, dvn, est.z_rel, psi, psi_dot, CAM)
    assert np.allclose(d, drel, atol=1e-4 * (1 + z))


# -- degenerate inputs, pure ----------------------------------------------------------------

GOOD = project(*POSES[1])
ATT = POSES[1][1]


def _degenerate_cases():
    u, n = (np.array(a) for a in GOOD)
    nan_u = u.copy()
    nan_u[2] = np.nan
    return {
        "coincident": (np.full(4, 300.0), np.full(4, 200.0), ATT),
        "collinear": (np.array([100.0, 150.0, 200.0, 250.0]), np.array([100.0] * 4), ATT),
        "outside": (u + 600.0, n, ATT),
        "nan pixel": (nan_u, n, ATT),
        "inf pixel": (u, n + np.inf, ATT),
        "nan attitude": (u, n, (np.nan, 0.0, 0.0)),
        "over the horizon": (u, n, (0.0, 1.6, 0.0)),
    }


@pytest.mark.parametrize("case", list(_degenerate_cases()))
def test_degenerate_inputs_pure(case):
    u, n, att = _degenerate_cases()[case]
    with pytest.raises(VisionError):
        estimate_position(u, n, *att, CAM)
    pipe = VisionPipeline(CAM)
    pipe.process(0.0, *GOOD, True, *ATT, 0.0)
    for t in (1 / 30, 2 / 30):
        est = pipe.process(t, u, n, True, *att, 0.0)
        assert not est.valid and est.reason
        values = [getattr(est, k) for k in ("ex", "ey", "ez", "dex", "dey", "dez", "z_rel")]
        assert all(math.isfinite(v) for v in values)


def test_not_visible_and_nan_yaw_rate_are_invalid():
    pipe = VisionPipeline(CAM)
    assert not pipe.process(0.0, *GOOD, False, *ATT, 0.0).valid
    assert not pipe.process(0.1, *GOOD, True, *ATT, 0.0).valid  # first frame: no flow yet
    assert pipe.process(0.2, *GOOD, True, *ATT, 0.0).valid
    assert not pipe.process(0.3, *GOOD, True, *ATT, float("nan")).valid
    assert not pipe.process(0.4, *GOOD, True, *ATT, 0.0).valid  # re-initializes
    assert pipe.process(1.4, *GOOD, True, *ATT, 0.0).valid is False  # gap > max_gap


# -- through FMI ------------------------------------------------------------------------------

STEP = 1.0 / 120.0  # four steps per frame at 30 frames/s
NAMES = ["ex", "ey", "ez", "dex", "dey", "dez", "z_rel", "z_d", "r_trg", "valid"]


def fmu_inputs(scn, spoil=None):
    """Camera-like inputs: a new frame every 4 steps, rendered at the frame's step time."""

    def at(t):
        k = int(round(t / STEP)) // 4
        tk = 4 * k * STEP
        u, n = scn.pixels(tk)
        _, att = scn.uav(tk)
        values = {f"u{i + 1}": float(u[i]) for i in range(4)}
        values.update({f"n{i + 1}": float(n[i]) for i in range(4)})
        values.update(visible=True, frame=k, phi=att[0], theta=att[1], psi=att[2])
        values["psi_dot"] = scn.psi_dot
        if spoil:
            values.update(spoil(k, values))
        return values

    return at


def test_fmu_estimates_and_holds_between_frames(fmu):
    res = simulate_single(
        fmu("VisionEstimator"), 1.0, STEP, inputs=fmu_inputs(MOVING), outputs=NAMES
    )
    # row i holds the outputs after the step from t_i: frame k = i // 4 is processed at 4k
    assert not res["valid"][:5].any() and res["valid"][5:].all()
    for i in range(9, len(res) - 4, 4):
        tk = (i - 1) * STEP
        (ex, ey, z_rel), _ = MOVING.errors(tk)
        _, dmid = MOVING.errors(tk - 2 * STEP)
        assert (res["ex"][i], res["ey"][i], res["z_rel"][i]) == pytest.approx(
            (ex, ey, z_rel), abs=1e-6
        )
        err = np.array([res["dex"][i], res["dey"][i], res["dez"][i]]) - dmid
        assert np.linalg.norm(err) <= 0.01 * np.linalg.norm(dmid)
        for j in range(1, 4):  # held until the next frame
            assert res["ex"][i + j] == res["ex"][i] and res["dex"][i + j] == res["dex"][i]


def test_fmu_kalman_option_runs(fmu):
    res = simulate_single(
        fmu("VisionEstimator"),
        3.0,
        STEP,
        start_values={"flow_method": 1, "kf_accel_noise": 3000.0},
        inputs=fmu_inputs(MOVING),
        outputs=NAMES,
    )
    _, d = MOVING.errors(3.0 - 4 * STEP)
    assert res["valid"][-1]
    err = np.array([res["dex"][-1], res["dey"][-1], res["dez"][-1]]) - d
    assert np.linalg.norm(err) <= 0.02 * np.linalg.norm(d)


def test_fmu_degenerate_inputs_hold_outputs(fmu):
    bad = {
        3: {"visible": False},
        4: {"u2": float("nan")},
        5: {
            "u1": 100.0,
            "u2": 100.0,
            "u3": 100.0,
            "u4": 100.0,
            "n1": 50.0,
            "n2": 50.0,
            "n3": 50.0,
            "n4": 50.0,
        },
        6: {
            "n1": 10.0,
            "n2": 20.0,
            "n3": 30.0,
            "n4": 40.0,
            "u1": 10.0,
            "u2": 20.0,
            "u3": 30.0,
            "u4": 40.0,
        },
        7: {"phi": float("nan")},
        8: {"u3": 9999.0},
    }
    scn = Scenario((0, 0, 5), (0, 0, 0), (0.1, 0.1, 0.3), (0, 0, 0), 0.0, (0.2, 0.1, 0), (0, 0, 0))
    res = simulate_single(
        fmu("VisionEstimator"),
        14 * 4 * STEP,
        STEP,
        inputs=fmu_inputs(scn, lambda k, v: bad.get(k, {})),
        outputs=NAMES,
    )
    for name in NAMES[:-1]:
        assert np.all(np.isfinite(res[name]))
    frame_rows = {k: 4 * k + 1 for k in range(14)}
    last_good = res[frame_rows[2]]
    assert last_good["valid"]
    for k in range(3, 10):  # bad frames 3..8, then frame 9 re-initializes the flow
        row = res[frame_rows[k]]
        assert not row["valid"]
        for name in NAMES[:-1]:
            assert row[name] == last_good[name]
    assert res[frame_rows[10]]["valid"]


def test_fmu_rejects_bad_parameters(fmu):
    with pytest.raises(SlaveError, match="upsilon"):
        simulate_single(
            fmu("VisionEstimator"), 0.01, STEP, start_values={"upsilon": 1.5}, outputs=["valid"]
        )


def test_the_kalman_matrices_cached_per_interval_give_the_same_bits():
    """F and Q are computed once per frame interval: the filter's estimates are bit-identical
    to rebuilding them every frame."""
    rng = np.random.default_rng(3)
    cached = FeatureFlowKalman(8, 0.5, 30.0, 300.0)
    rebuilt = FeatureFlowKalman(8, 0.5, 30.0, 300.0)
    rebuilt._matrices = rebuilt._compute_matrices  # no cache
    p = rng.uniform(100, 500, 8)
    cached.reset(p)
    rebuilt.reset(p)
    for _ in range(300):
        dt = float(rng.choice([1 / 30, 0.033, 0.034, 2 / 30]))
        p = p + rng.normal(0, 2, 8)
        a, b = cached.update(p, dt), rebuilt.update(p, dt)
        assert all(np.array_equal(x, y) for x, y in zip(a, b))
    assert len(cached._cache) == 4


def delayed_inputs(scn, latency_steps):
    """:func:`fmu_inputs` with each image arriving ``latency_steps`` steps after its exposure
    (its ``exposure_time`` with it), while the attitude and the altimeter are of now. (Here
    the inputs of the step from t are the values at t, which the estimator files under the
    step: an exposure at t falls in that step, ``(t, t + STEP]``, as in a system, where a
    step's inputs are its sources' values at its end.)"""
    on_time = fmu_inputs(scn)

    def at(t):
        k = int(round(t / STEP))
        exposed = on_time(max(k - latency_steps, 0) * STEP)
        _, att = scn.uav(t)
        values = {name: exposed[name] for name in exposed if name[0] in "un"}
        frame = exposed["frame"] if k >= latency_steps else -1
        exposure = (4 * max(frame, 0) + 0.5) * STEP
        values.update(visible=frame >= 0, frame=frame, phi=att[0], theta=att[1], psi=att[2],
                      psi_dot=scn.psi_dot, exposure_time=exposure)  # fmt: skip
        return values

    return at


def test_fmu_levels_a_late_image_with_the_attitude_of_its_exposure(fmu):
    """Images 5 steps (42 ms) late: the estimates are of the exposure, exactly as the ones on
    time (eq 37 with the attitude of then, from the estimator's history), stamped with the
    exposure time; with the attitude of the moment the image arrives they would not be."""
    late = simulate_single(fmu("VisionEstimator"), 1.0, STEP, inputs=delayed_inputs(MOVING, 5),
                           outputs=NAMES + ["estimate_time"])  # fmt: skip
    on_time = simulate_single(fmu("VisionEstimator"), 1.0, STEP, inputs=fmu_inputs(MOVING),
                              outputs=NAMES)  # fmt: skip
    rows = np.flatnonzero(np.diff(late["estimate_time"]) > 0) + 1
    assert len(rows) > 20
    for i in rows:
        frame = math.floor(late["estimate_time"][i] / (4 * STEP))
        j = 4 * frame + 1  # the on-time row that first shows that frame's estimate
        for name in ("ex", "ey", "z_rel", "dex", "dey", "dez"):
            assert late[name][i] == pytest.approx(on_time[name][j], abs=1e-12), name
        assert i - j == 5
    # and the present attitude would have mattered: without the exposure time the late
    # images are levelled with the attitude of their arrival, centimetres off
    untimed = lambda t: {**delayed_inputs(MOVING, 5)(t), "exposure_time": -1.0}  # noqa: E731
    now = simulate_single(fmu("VisionEstimator"), 1.0, STEP, inputs=untimed, outputs=NAMES)
    assert np.abs(now["ex"][rows] - late["ex"][rows]).max() > 0.01


def test_the_attitude_history_returns_the_step_an_exposure_fell_in():
    from fmus.parts.input_history import InputHistory

    history = InputHistory(0.01)
    for k in range(30):
        history.append(k * 1e-3, (k + 1) * 1e-3, (k,))
    assert history.at(0.0295) == (0.029, (29,))  # within the present step: now
    assert history.at(0.025) == (0.024, (24,))  # on the grid: the step that ends there
    assert history.at(0.0249) == (0.024, (24,))
    assert history.at(0.02) == (0.019, (19,)) and history.stale == 0
    assert history.at(0.001) == (0.019, (19,)) and history.stale == 1  # older: the oldest
