"""MissionGuidance: phase transitions through FMI with scripted inputs, the track-phase error
shaping, the whole mission with the plant and controller, and the lock from 20 m with the
Camera and VisionEstimator in the loop."""

import math

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from fmus.camera import CameraModel
from fmus.controller import SlidingModeControllerModel
from fmus.guidance import CROSS, LOST, SEARCH, TRACK, MissionGuidanceModel
from fmus.model import ModelError
from fmus.quadrotor import QuadrotorModel
from fmus.vision_estimator import VisionEstimatorModel
from orchestrator.errors import SlaveError
from quadtrack import simulate_single

OUTS = ["phase", "ex", "ey", "ez", "dex", "dey", "dez", "x_ref", "y_ref", "z_ref", "psi_d"]


def first_time(res, phase):
    hits = np.nonzero(res["phase"] == phase)[0]
    return res["time"][hits[0]] if len(hits) else None


# -- through FMI, scripted inputs ---------------------------------------------------------------


def test_fmu_validates(fmu):
    assert validate_fmu(str(fmu("MissionGuidance"))) == []


def test_fmu_phase_sequence_detect_lose_and_search_again(fmu):
    """GPS held at the search start point: cross ends at once, search climbs; the target is
    seen (visible and in_cca) from 2 s, so track at 2 + confirm_time; the estimate drops at
    4 s, so lost at 4 + lost_time; not seen again, so search again after lost_hold_time."""

    def inputs(t):
        seen = 2.0 <= t < 4.0
        return {
            "x": 8.0, "y": 7.0, "z": 5.0,
            "visible": seen, "in_cca": seen, "vis_valid": seen, "r_cca": 2.4,
            "vis_ex": 0.5, "vis_ey": -0.2, "vis_ez": -1.0,
        }  # fmt: skip

    res = simulate_single(
        fmu("MissionGuidance"), 10.0, inputs=inputs, outputs=OUTS, start_values={"track_mode": 0}
    )
    assert res["phase"][0] == CROSS
    assert first_time(res, SEARCH) == pytest.approx(0.002)  # climb done, then arrived
    assert first_time(res, TRACK) == pytest.approx(2.2, abs=2e-3)
    assert first_time(res, LOST) == pytest.approx(4.5, abs=2e-3)
    back = res[res["time"] > 4.6]
    assert first_time(back, SEARCH) == pytest.approx(7.5, abs=2e-3)
    # in track: the vision errors once the soft-start clip has grown (here well centred)
    mid = res[(res["time"] > 3.0) & (res["time"] < 3.9)]
    assert np.all(mid["ex"] == 0.5) and np.all(mid["ey"] == -0.2) and np.all(mid["ez"] == -1.0)
    # in search the reference climbs at v_climb = 1.5 m/s and ez = z_ref - z
    s = res[(res["time"] > 1.5) & (res["time"] < 2.0)]
    assert np.all(np.diff(s["z_ref"]) <= 1.5e-3 + 1e-12)
    assert s["ez"] == pytest.approx(np.minimum(s["z_ref"] - 5.0, 1.5))


def test_fmu_forced_track_start_and_modes(fmu):
    seen = {"visible": True, "in_cca": True, "vis_valid": True, "x": 0.0, "z": 0.1}
    path = fmu("MissionGuidance")
    forced = simulate_single(
        path, 2.0, inputs=seen, outputs=["phase"],
        start_values={"track_mode": 1, "track_start_time": 1.5},
    )  # fmt: skip
    assert first_time(forced, TRACK) == pytest.approx(1.5, abs=1.5e-3)
    detect = simulate_single(path, 2.0, inputs=seen, outputs=["phase"])  # mode 2: first
    assert first_time(detect, TRACK) == pytest.approx(0.2, abs=1.5e-3)
    never = simulate_single(
        path, 2.0, inputs={"x": 0.0}, outputs=["phase"], start_values={"track_mode": 0}
    )
    assert np.all(never["phase"] == CROSS)


def test_fmu_nan_input_fails_the_step_with_a_clear_message(fmu):
    with pytest.raises(SlaveError, match=r"input vis_ex is nan"):
        simulate_single(
            fmu("MissionGuidance"), 0.01, inputs={"vis_ex": float("nan")}, outputs=["phase"]
        )


def test_bad_parameters_are_refused():
    with pytest.raises(ModelError, match="track_mode"):
        MissionGuidanceModel(track_mode=5).initialize()
    with pytest.raises(ModelError, match="v_cross"):
        MissionGuidanceModel(v_cross=0.0).initialize()


# -- track-phase error shaping (pure) -----------------------------------------------------------


def tracking(**inputs):
    g = MissionGuidanceModel(track_mode=1, track_start_time=0.0, z=20.0, r_cca=9.6, e_h_ramp=0.0)
    g.initialize()
    for name, value in inputs.items():
        setattr(g, name, value)
    g.vis_valid = True
    g.step(0.0, 1e-3)
    assert g.phase == TRACK
    return g


def test_track_errors_are_clipped_and_descent_waits_for_centring():
    g = tracking(vis_ex=6.0, vis_ey=-8.0, vis_ez=-10.0)
    assert (g.ex, g.ey) == pytest.approx((1.2, -1.6))  # |e_h| clipped to 2 m, direction kept
    assert g.ez == 0.0  # 10 m off > 9.6 / 4: hold altitude
    assert (g.x_ref, g.y_ref) == pytest.approx((6.0, -8.0))  # the target estimate
    g = tracking(vis_ex=2.0, vis_ey=0.0, vis_ez=-10.0)
    assert g.ez == -1.5  # 2 m is within a quarter of the 9.6 m half-footprint: descend
    g = tracking(vis_ex=2.5, vis_ey=0.0, vis_ez=-10.0)
    assert g.ez == 0.0
    g = tracking(vis_ex=1.0, vis_ey=1.0, vis_ez=-10.0)
    assert g.ez == -1.5  # centred: descent, clipped to 1.5 m
    g = tracking(vis_ex=5.0, vis_ey=0.0, vis_ez=3.0)
    assert g.ez == 1.5  # climbing is always allowed
    g = tracking(vis_ex=0.1, vis_dex=0.7, vis_dey=-0.3, vis_dez=0.2)
    assert (g.dex, g.dey, g.dez) == (0.7, -0.3, 0.2)


def test_short_dropout_dead_reckons_the_target_then_lost_holds():
    g = tracking(vis_ex=1.0, vis_ey=0.0, vis_dex=0.8, vis_dey=0.0)
    g.vis_valid = False
    t = 1e-3
    for _ in range(300):
        g.step(t, 1e-3)
        t += 1e-3
    assert g.phase == TRACK
    assert g.x_ref == pytest.approx(1.0 + 0.8 * 0.3, abs=2e-3)
    assert g.dex == pytest.approx(0.8) and g.ez == pytest.approx(0.0)
    for _ in range(300):
        g.step(t, 1e-3)
        t += 1e-3
    assert g.phase == LOST
    assert (g.ex, g.ey, g.ez, g.dex) == pytest.approx((0.0, 0.0, 0.0, 0.0))
    g.visible = True
    g.vis_valid = True
    g.step(t, 1e-3)
    assert g.phase == TRACK


def test_guidance_errors_are_reference_minus_gps():
    g = MissionGuidanceModel(track_mode=0)
    g.x, g.y, g.z, g.vx = 0.2, -0.1, 0.3, 0.05
    g.initialize()
    g.step(0.0, 1e-3)
    assert g.ex == pytest.approx(g.x_ref - g.x)
    assert g.ez == pytest.approx(g.z_ref - g.z)
    assert g.dex == pytest.approx(-0.05)
    assert g.dez == pytest.approx(g.a_max * 1e-3)  # the climb starts at a_max


# -- closed loops (in-process) ------------------------------------------------------------------


def wire_controller(c, g, p):
    c.ex, c.ey, c.ez, c.dex, c.dey, c.dez, c.psi_d = g.ex, g.ey, g.ez, g.dex, g.dey, g.dez, g.psi_d
    c.phi, c.theta, c.psi = p.imu_phi, p.imu_theta, p.imu_psi
    c.p, c.q, c.r = p.imu_p, p.imu_q, p.imu_r
    c.vx, c.vy, c.vz = p.gps_vx, p.gps_vy, p.gps_vz


def wire_gps(g, p):
    g.x, g.y, g.z, g.vx, g.vy, g.vz = p.gps_x, p.gps_y, p.gps_z, p.gps_vx, p.gps_vy, p.gps_vz


def test_mission_cross_and_search_with_plant_and_controller():
    """No target: cross at 5 m to (8, 7), climb to 20 m, then the circle of radius r_cca."""
    p = QuadrotorModel()
    p.initialize()
    g = MissionGuidanceModel(track_mode=0)
    c = SlidingModeControllerModel()
    wire_gps(g, p)
    g.initialize()
    wire_controller(c, g, p)
    c.initialize()
    dt = 1e-3
    log = []
    for k in range(70000):
        t = k * dt
        wire_gps(g, p)
        g.r_cca = 0.48 * p.z  # the Camera's r_cca at level attitude
        g.step(t, dt)
        wire_controller(c, g, p)
        c.step(t, dt)
        p.w1, p.w2, p.w3, p.w4 = c.w1, c.w2, c.w3, c.w4
        p.step(t, dt)
        log.append((t + dt, g.phase, p.x, p.y, p.z, g.x_ref, g.y_ref, g.z_ref))
    log = np.array(log)
    t, phase = log[:, 0], log[:, 1]
    cross = log[phase == CROSS]
    t_search = t[phase == SEARCH][0]
    print(f"\nmission: search starts at t = {t_search:.2f} s")
    assert 8.0 < t_search < 16.0
    assert np.all(cross[:, 4] < 5.0 + 0.05)  # cruise altitude not overshot
    flying = cross[np.hypot(cross[:, 2], cross[:, 3]) > 0.5]
    assert np.all(np.abs(flying[:, 4] - 5.0) < 0.05)  # crossed at 5 m
    vref = np.hypot(np.diff(log[:, 5]), np.diff(log[:, 6])) / dt
    assert np.max(vref) <= 2.0 + 1e-6  # bounded reference speed
    assert np.max(np.abs(np.diff(log[:, 7]))) / dt <= 1.5 + 1e-6
    late = log[t > 50.0]
    radius = np.hypot(late[:, 2] - 8.0, late[:, 3] - 7.0)
    assert np.all(np.abs(late[:, 4] - 20.0) < 0.05)
    assert np.all(np.abs(radius - 9.6) < 0.3)
    assert np.max(np.abs(np.diff(np.arctan2(late[:, 3] - 7.0, late[:, 2] - 8.0)))) > 0


def test_lock_from_20m_with_the_target_6m_off_keeps_it_in_view():
    """Camera + VisionEstimator + guidance + controller + plant, target static 6 m off centre
    along the narrower image axis at 20 m; tracking forced at t = 0."""
    p = QuadrotorModel(z0=20.0)
    p.initialize()
    cam = CameraModel(xt=0.0, yt=6.0, zt=0.0, psit=0.3, latency=0.0)  # (the lock on time)
    est = VisionEstimatorModel()
    g = MissionGuidanceModel(track_mode=1, track_start_time=0.0)
    c = SlidingModeControllerModel()

    def wire_camera():
        cam.x, cam.y, cam.z, cam.phi, cam.theta, cam.psi = p.x, p.y, p.z, p.phi, p.theta, p.psi

    def wire_estimator():
        for i in "1234":
            setattr(est, "u" + i, getattr(cam, "u" + i))
            setattr(est, "n" + i, getattr(cam, "n" + i))
        est.visible, est.frame = cam.visible, cam.frame
        est.phi, est.theta, est.psi, est.psi_dot = p.imu_phi, p.imu_theta, p.imu_psi, p.imu_psi_dot

    def wire_guidance():
        wire_gps(g, p)
        g.visible, g.in_cca, g.r_cca = cam.visible, cam.in_cca, cam.r_cca
        g.vis_ex, g.vis_ey, g.vis_ez = est.ex, est.ey, est.ez
        g.vis_dex, g.vis_dey, g.vis_dez, g.vis_valid = est.dex, est.dey, est.dez, est.valid

    wire_camera()
    cam.initialize()
    wire_estimator()
    est.initialize()
    wire_guidance()
    g.initialize()
    wire_controller(c, g, p)
    c.initialize()
    dt = 1e-3
    log = []
    for k in range(30000):
        t = k * dt
        wire_camera()
        cam.step(t, dt)
        wire_estimator()
        est.step(t, dt)
        wire_guidance()
        g.step(t, dt)
        wire_controller(c, g, p)
        c.step(t, dt)
        p.w1, p.w2, p.w3, p.w4 = c.w1, c.w2, c.w3, c.w4
        p.step(t, dt)
        log.append((t + dt, cam.visible, g.phase, p.x, p.y, p.z, est.z_d, est.z_rel))
    log = np.array(log)
    visible, phase = log[:, 1], log[:, 2]
    x, y, z = log[:, 3], log[:, 4], log[:, 5]
    after_first_frame = log[:, 0] > 0.05
    assert np.all(visible[after_first_frame] == 1.0), "target left the image"
    assert np.all(phase[after_first_frame] == TRACK)
    end = log[-1]
    h_err = math.hypot(x[-1] - 0.0, y[-1] - 6.0)
    print(
        f"\nlock from 20 m, 6 m off: always in view; after 30 s horizontal error "
        f"{h_err:.3f} m, z = {z[-1]:.2f} m, z_rel = {end[7]:.2f}, z_d = {end[6]:.2f}"
    )
    assert h_err < 0.1
    assert abs(end[7] - end[6]) < 0.15  # descended to z_d
    assert z[-1] < 6.0


# the level footprint's closed form at the end of the climb (z = 20 m, the camera 0.05 m below
# the centre of mass, looking straight down): half the shorter image side, n0 / fn, times the height
LEVEL_RADIUS = 240.0 / (125000.0 * 0.004) * (20.0 - 0.05)


@pytest.mark.parametrize(
    "source, r_cca_level, r_cca, expected",
    [
        (0, 9.58, 9.70, 9.58),  # the Camera's level coverage
        (0, 0.0, 9.70, 9.70),  # else its r_cca
        (0, 0.0, 0.0, LEVEL_RADIUS),  # unconnected: computed
        (1, 9.58, 9.70, LEVEL_RADIUS),  # from the intrinsics, whatever the Camera says
    ],
)
def test_search_circle_radius_is_latched_from_the_level_coverage(
    source, r_cca_level, r_cca, expected
):
    """A UAV that follows its reference exactly: the circle it is sent on has the level
    coverage radius (the tilted r_cca of the moment is larger), r_cca without it."""
    g = MissionGuidanceModel(track_mode=0, footprint_source=source, x=0.0, y=0.0, z=0.1)
    g.initialize()
    g.r_cca_level, g.r_cca = r_cca_level, r_cca
    dt, radii = 0.01, []
    for k in range(6000):
        g.step(k * dt, dt)
        g.x, g.y, g.z = g.x_ref, g.y_ref, g.z_ref  # perfect tracking
        g.vx = g.vy = g.vz = 0.0
        if g.phase == SEARCH and abs(g.z - 20.0) < 1e-9:
            radii.append(math.hypot(g.x_ref - 8.0, g.y_ref - 7.0))
    # computed at the height of the step that ends the climb (within 0.1 mm of 20 m here)
    tolerance = 1e-9 if expected != LEVEL_RADIUS else 1e-4
    assert radii and radii[-1] == pytest.approx(expected, abs=tolerance)


def test_the_footprint_from_the_estimated_attitude_and_the_altimeter():
    """footprint_source 1: the half-footprint of the no-descent rule is the Camera's r_cca of
    the pose the guidance estimates (the camera's intrinsics, its mount), whatever the r_cca
    input says; level, it is (h - 0.05) tan(fov'/2), tan = 480 / (2 x 500) = 0.48; the search
    radius the level footprint at the climb's height."""
    from fmus.parts.coverage import Coverage

    g = MissionGuidanceModel(footprint_source=1, phi=0.1, theta=-0.15, psi=0.7, z=20.0,
                             r_cca=100.0, r_cca_level=100.0)  # fmt: skip
    g.initialize()
    camera = CameraModel(x=3.0, y=-2.0, z=4.4, phi=0.1, theta=-0.15, psi=0.7, latency=0.0)
    camera.initialize()
    assert g._coverage.half_footprint(4.4, 1) == pytest.approx(camera.r_cca, rel=1e-12)
    assert g._coverage.search_radius() == pytest.approx((20.0 - 0.05) * 0.48, rel=1e-12)
    level = Coverage(MissionGuidanceModel(footprint_source=1))
    assert level.half_footprint(4.4, 0) == pytest.approx((4.4 - 0.05) * 0.48, rel=1e-12)
    g.footprint_source = 0  # the Camera's inputs
    assert g._coverage.half_footprint(4.4, 2) == 100.0 and g._coverage.search_radius() == 100.0
    with pytest.raises(ModelError, match="parameter footprint_source"):
        MissionGuidanceModel(footprint_source=2).initialize()
