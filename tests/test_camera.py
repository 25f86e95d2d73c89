"""The Camera FMU: projection (eq 31-33) against an independent camera matrix, visibility,
sample-and-hold, pixel noise and the coverage area (section 4.2) from geometry."""

import math

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from fmus.camera import CameraModel
from fmus.model import ModelError
from orchestrator.errors import SlaveError
from quadtrack import simulate_single

F, KX, KY, U0, N0, W, H = 0.004, 125000.0, 125000.0, 320.0, 240.0, 640, 480
S = 0.2
PIXELS = [f"{c}{i}" for c in "un" for i in range(1, 5)]
FLAGS = ["vis1", "vis2", "vis3", "vis4", "visible"]
CCA = ["x_cca", "y_cca", "dx_cov", "dy_cov", "r_cca", "r_cca_level", "in_cca", "cca_valid"]
ALL = PIXELS + FLAGS + ["frame"] + CCA


# -- an independent projection: the 3x4 camera matrix built by hand with numpy ---------------


def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def camera_matrix(x, y, z, phi, theta, psi):
    """P = K [Rc^T | -Rc^T Oc] with Rc = R diag(1, -1, -1), Oc = p + R (0, 0, -0.05)."""
    r = rot_z(psi) @ rot_y(theta) @ rot_x(phi)
    rc = r @ np.diag([1.0, -1.0, -1.0])
    oc = np.array([x, y, z]) + r @ np.array([0.0, 0.0, -0.05])
    k = np.array([[KX * F, 0, U0], [0, KY * F, N0], [0, 0, 1.0]])
    return k @ np.hstack([rc.T, (-rc.T @ oc)[:, None]])


def expected_pixels(pose, target):
    xt, yt, zt, psit = target
    corners = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]], float) * S
    world = (rot_z(psit)[:2, :2] @ corners.T).T + [xt, yt]
    homog = np.hstack([world, np.full((4, 1), zt), np.ones((4, 1))])
    image = camera_matrix(*pose) @ homog.T
    return image[0] / image[2], image[1] / image[2]


def pose_inputs(pose, target=(0.0, 0.0, 0.0, 0.0)):
    names = ("x", "y", "z", "phi", "theta", "psi", "xt", "yt", "zt", "psit")
    return dict(zip(names, (*pose, *target)))


def one_frame(fmu, pose, target=(0.0, 0.0, 0.0, 0.0), start_values=None):
    """The frame-0 outputs (taken at initialization) for one pose, through FMI (no latency:
    the outputs of an image at once; the latency has tests of its own)."""
    result = simulate_single(
        fmu("Camera"),
        stop_time=0.001,
        step=0.001,
        start_values={"latency": 0.0, **(start_values or {})},
        inputs=pose_inputs(pose, target),
        outputs=ALL,
    )
    return result[0]


def pixels_of(row):
    return (
        np.array([row[f"u{i}"] for i in range(1, 5)]),
        np.array([row[f"n{i}"] for i in range(1, 5)]),
    )


def model(pose, target=(0.0, 0.0, 0.0, 0.0), **params):
    camera = CameraModel(**pose_inputs(pose, target), **{"latency": 0.0, **params})
    camera.initialize()
    return camera


# -- tests --------------------------------------------------------------------------------


def test_fmu_validates_with_the_shared_interface(fmu):
    path = fmu("Camera")
    assert validate_fmu(str(path)) == []
    variables = {v.name: v for v in read_model_description(str(path)).modelVariables}
    for name in ["x", "y", "z", "phi", "theta", "psi", "xt", "yt", "zt", "psit"]:
        assert variables[name].causality == "input"
    for name in ALL:
        assert variables[name].causality == "output"
    assert variables["frame"].type == "Integer" and variables["visible"].type == "Boolean"
    assert variables["u1"].unit == "px" and variables["r_cca"].unit == "m"


def test_target_below_a_level_camera_is_centred_with_the_right_size(fmu):
    z = 5.0
    row = one_frame(fmu, (1.0, 2.0, z, 0, 0, 0), (1.0, 2.0, 0.0, 0.0))
    u, n = pixels_of(row)
    h = z - 0.05
    assert u.mean() == pytest.approx(U0, abs=1e-9) and n.mean() == pytest.approx(N0, abs=1e-9)
    side = F * KX * 2 * S / h
    assert abs(u[0] - u[1]) == pytest.approx(side, rel=1e-12)  # vertices 1-2 differ along x
    assert abs(n[1] - n[2]) == pytest.approx(side, rel=1e-12)  # vertices 2-3 differ along y
    # vertex 1 (+s, +s) is forward-left: u > u0 (forward), n < n0 (n grows to the right)
    assert u[0] > U0 and n[0] < N0
    assert row["visible"] and all(row[f"vis{i}"] for i in range(1, 5))


@pytest.mark.parametrize(
    "pose, target",
    [
        ((0, 0, 5, 0.0, 0.0, 0.7), (0.5, -0.3, 0.0, 0.3)),
        ((0, 0, 5, 0.2, 0.0, 0.0), (0.5, -0.3, 0.0, 0.3)),
        ((0, 0, 5, 0.0, -0.25, 0.0), (0.5, -0.3, 0.0, 0.3)),
        ((1, -2, 7, 0.15, 0.1, -2.0), (2.0, -1.0, 0.0, 1.0)),
    ],
)
def test_projection_matches_an_independent_camera_matrix(fmu, pose, target):
    row = one_frame(fmu, pose, target)
    u, n = pixels_of(row)
    eu, en = expected_pixels(pose, target)
    np.testing.assert_allclose(u, eu, atol=1e-9)
    np.testing.assert_allclose(n, en, atol=1e-9)


def test_attitude_moves_the_image_the_way_the_geometry_says(fmu):
    below = (0.0, 0.0, 0.0, 0.0)

    def centroid(pose, target=below):
        u, n = pixels_of(one_frame(fmu, pose, target))
        return u.mean(), n.mean()

    # Nose down (theta > 0): the optical axis tilts backwards, the target below moves forward.
    u, n = centroid((0, 0, 5, 0.0, 0.1, 0.0))
    assert u > U0 + 10 and n == pytest.approx(N0, abs=1e-9)
    # Right side down (phi > 0): the camera looks left, the target below appears to the right.
    u, n = centroid((0, 0, 5, 0.1, 0.0, 0.0))
    assert n > N0 + 10 and u == pytest.approx(U0, abs=1e-9)
    # A target 2 m along +x: ahead at psi = 0; on the right once the UAV faces +y.
    ahead = (2.0, 0.0, 0.0, 0.0)
    u, n = centroid((0, 0, 5, 0, 0, 0.0), ahead)
    assert u > U0 + 100 and n == pytest.approx(N0, abs=1e-9)
    u, n = centroid((0, 0, 5, 0, 0, math.pi / 2), ahead)
    assert n > N0 + 100 and u == pytest.approx(U0, abs=1e-9)


def test_mount_angles_rotate_the_camera_in_the_body_frame():
    pose, target = (0.0, 0.0, 5.0, 0.0, 0.0, 0.0), (0.3, 0.2, 0.0, 0.1)
    # A camera mounted pitched by 0.2 sees what a body pitched by 0.2 sees (its offset aside).
    mounted = model(pose, target, cam_pitch=0.2, cam_z=0.0)
    pitched = model((0.0, 0.0, 5.0, 0.0, 0.2, 0.0), target, cam_z=0.0)
    assert mounted.u1 == pytest.approx(pitched.u1) and mounted.n3 == pytest.approx(pitched.n3)


def test_level_footprint_is_two_h_tan_half_fov_and_r_cca_inscribed(fmu):
    z = 20.05
    h = z - 0.05
    tan_u, tan_n = (W / 2) / (KX * F), (H / 2) / (KY * F)
    for psi in (0.0, 0.9):
        row = one_frame(fmu, (8.0, 7.0, z, 0.0, 0.0, psi), (8.0 + 9.0, 7.0, 0.0, 0.0))
        assert row["cca_valid"]
        assert row["dx_cov"] == pytest.approx(2 * h * tan_u, rel=1e-12)
        assert row["dy_cov"] == pytest.approx(2 * h * tan_n, rel=1e-12)
        assert row["r_cca"] == pytest.approx(h * tan_n, rel=1e-12)  # about 9.6 m at 20 m
        assert row["x_cca"] == pytest.approx(8.0, abs=1e-9)
        assert row["y_cca"] == pytest.approx(7.0, abs=1e-9)
        assert row["in_cca"]  # 9 m off centre, r_cca = 9.6 m
        assert row["r_cca_level"] == row["r_cca"]  # level: the same footprint
    row = one_frame(fmu, (8.0, 7.0, z, 0.0, 0.0, 0.0), (8.0, 7.0 + 9.8, 0.0, 0.0))
    assert not row["in_cca"]


def test_level_coverage_radius_does_not_depend_on_the_tilt(fmu):
    """r_cca_level is the hover footprint's r_cca at the present height: h tan(fov'/2) with h
    the level camera's height z + cam_z, whatever the tilt; r_cca itself grows with it."""
    z = 20.05
    tan_n = (H / 2) / (KY * F)
    level = one_frame(fmu, (8.0, 7.0, z, 0.0, 0.0, 0.4), (8.0, 7.0, 0.0, 0.0))
    for phi, theta in ((0.12, 0.0), (0.0, -0.15), (0.1, 0.1)):
        row = one_frame(fmu, (8.0, 7.0, z, phi, theta, 0.4), (8.0, 7.0, 0.0, 0.0))
        assert row["r_cca_level"] == pytest.approx((z - 0.05) * tan_n, rel=1e-12)
        assert row["r_cca"] > level["r_cca"] + 0.01  # the tilted footprint is larger


def test_pitched_footprint_matches_the_tangent_formula():
    """Pure pitch: lines of constant u map to lines of constant x, so the extent along the
    heading is h (tan(theta + fov/2) - tan(theta - fov/2)), centred behind the UAV."""
    theta, h = 0.3, 10.0
    camera = model((0.0, 0.0, h, 0.0, theta, 0.0), cam_z=0.0)
    a = math.atan((W / 2) / (KX * F))
    assert camera.dx_cov == pytest.approx(h * (math.tan(theta + a) - math.tan(theta - a)))
    assert camera.y_cca == pytest.approx(0.0, abs=1e-9)
    assert camera.x_cca < -h * math.tan(theta) + 1e-9  # a trapezoid widening backwards
    # The footprint's far (back) edge is wider than the near edge: dy_cov is the back edge.
    b = (H / 2) / (KY * F)
    assert camera.dy_cov == pytest.approx(2 * b * h / math.cos(theta + a) * math.cos(a))


def moving_target_run(fmu, latency):
    """1 s of a level camera over a moving, turning target, through FMI."""
    return simulate_single(
        fmu("Camera"),
        stop_time=1.0,
        step=1e-3,
        start_values={"latency": latency},
        inputs=lambda t: pose_inputs((0, 0, 5, 0, 0, 0), (t, 0.2 * t, 0.0, 0.5 * t)),
        outputs=ALL + ["exposure_time"],
    )


def test_sample_and_hold_changes_only_at_frames_and_counts_them(fmu):
    result = moving_target_run(fmu, 0.0)
    frames = result["frame"]
    assert frames[0] == 0 and frames[-1] == 30
    changed = np.flatnonzero(np.diff(frames)) + 1
    assert list(frames[changed]) == list(range(1, 31))
    # Frame k appears in the first row with time >= k / 30 (integer counting, no drift).
    expected_rows = [math.ceil(k * 1000 / 30 - 1e-9) for k in range(1, 31)]
    assert list(changed) == expected_rows
    for name in PIXELS + ["x_cca", "r_cca"]:
        moved = np.flatnonzero(np.diff(result[name])) + 1
        assert set(moved) <= set(changed), name
    assert len(np.flatnonzero(np.diff(result["u1"]))) == 30  # the target moves every frame
    # Each frame shows the pose of the step in which it was taken (inputs at t - 1 ms).
    for row_index in changed[::7]:
        t = result["time"][row_index - 1]
        eu, en = expected_pixels((0, 0, 5, 0, 0, 0), (t, 0.2 * t, 0.0, 0.5 * t))
        u, n = pixels_of(result[row_index])
        np.testing.assert_allclose(u, eu, atol=1e-9)
        np.testing.assert_allclose(n, en, atol=1e-9)


def test_latency_delays_each_image_and_carries_its_exposure_time(fmu):
    """Image k, exposed at k / 30 s, appears at the first step end >= k / 30 + latency with
    the pixels of its exposure (those the camera without latency shows from k / 30 on) and
    exposure_time k / 30; without latency the outputs are the same with no delay."""
    latency = 0.05
    now, late = moving_target_run(fmu, 0.0), moving_target_run(fmu, latency)
    assert late["frame"][-1] == math.floor((1.0 - latency) * 30 + 1e-6)
    changed = np.flatnonzero(np.diff(late["frame"])) + 1
    assert list(late["frame"][changed]) == list(range(1, len(changed) + 1))
    rows = [math.ceil((k / 30 + latency) * 1000 - 1e-6) for k in range(1, len(changed) + 1)]
    assert list(changed) == rows
    np.testing.assert_allclose(late["exposure_time"][changed], late["frame"][changed] / 30,
                               atol=1e-12)  # fmt: skip
    assert late["exposure_time"][0] == 0.0 and late["frame"][0] == 0  # image 0 at once
    for name in PIXELS + FLAGS + CCA:
        assert late[name][0] == now[name][0]
    for k, row in zip(range(1, len(changed) + 1), changed):
        exposed = math.ceil(k * 1000 / 30 - 1e-9)  # the row of image k without latency
        for name in PIXELS + FLAGS + CCA:
            assert late[name][row] == now[name][exposed], (k, name)
    np.testing.assert_array_equal(now["exposure_time"][1:], now["frame"][1:] / 30)


def test_latency_longer_than_a_frame_keeps_every_image():
    """With 80 ms (2.4 frame periods) three images are on their way at times; each still
    comes out, in order, at its exposure plus the latency (the pure model)."""
    camera = model((0, 0, 5, 0, 0, 0), latency=0.08)
    seen, dt = [], 1e-3
    for k in range(1000):
        camera.step(k * dt, dt)
        if not seen or camera.frame != seen[-1][0]:
            seen.append((camera.frame, camera.exposure_time, (k + 1) * dt))
    assert [f for f, _, _ in seen[1:]] == list(range(1, 28))
    for frame, exposure, shown in seen[1:]:
        assert exposure == pytest.approx(frame / 30, abs=1e-12)
        assert 0.08 - 1e-9 <= shown - exposure < 0.08 + 1e-3
    with pytest.raises(ModelError, match="parameter latency = -0.01"):
        model((0, 0, 5, 0, 0, 0), latency=-0.01)


def test_frame_rate_parameter_and_long_run_counting():
    camera = model((0, 0, 5, 0, 0, 0), frame_rate=25.0)
    dt = 1e-3
    for k in range(100_000):  # 100 s
        camera.step(k * dt, dt)
    assert camera.frame == 2500


def test_visibility_at_the_image_border(fmu):
    z = 5.0
    h = z - 0.05
    # Place vertex 1 (+s, +s) at u = width +/- 0.5 px (psit = 0, target ahead).
    for offset, inside in ((-0.5, True), (0.5, False)):
        x1 = (W + offset - U0) * h / (KX * F)  # forward distance of vertex 1
        row = one_frame(fmu, (0, 0, z, 0, 0, 0), (x1 - S, 0.0, 0.0, 0.0))
        assert row["u1"] == pytest.approx(W + offset, abs=1e-9)
        assert bool(row["vis1"]) is inside and bool(row["vis4"]) is inside
        assert row["vis2"] and row["vis3"]
        assert bool(row["visible"]) is inside
    # Left border n = 0: vertex 2 (-s, +s) is on the left (n < n0).
    y2 = (N0 + 0.5) * h / (KY * F)
    row = one_frame(fmu, (0, 0, z, 0, 0, 0), (0.0, y2 - S, 0.0, 0.0))
    assert row["n2"] == pytest.approx(-0.5, abs=1e-9)
    assert not row["vis1"] and not row["vis2"] and row["vis3"] and not row["visible"]


@pytest.mark.parametrize(
    "pose",
    [
        (0, 0, 5, math.pi, 0, 0),  # upside down: the ground is behind the camera
        (0, 0, -1, 0, 0, 0),  # below the ground
        (0, 0, 0.05, 0, 0, 0),  # camera exactly on the ground plane: depth 0
        (0, 0, 0.0, 0, 0, 0),  # the default inputs
        (0, 0, 5, 0, math.pi / 2, 0),  # camera horizontal, looking backwards: the target behind it
        (0, 0, 5, 0, 1.2, 0),  # the horizon inside the image: unbounded footprint
    ],
)
def test_behind_or_below_is_not_visible_and_never_nan(fmu, pose):
    result = simulate_single(
        fmu("Camera"),
        stop_time=0.1,
        step=1e-3,
        inputs=pose_inputs(pose, (0.3, 0.0, 0.0, 0.2)),
        outputs=ALL,
    )
    for name in ALL:
        assert np.all(np.isfinite(result[name].astype(float))), name
    assert not result["visible"].any()
    if pose[2] <= 0.05 or pose[4] >= 1.2 or pose[3] == math.pi:
        assert not result["cca_valid"].any() and not result["in_cca"].any()
        assert np.all(result["r_cca"] == 0.0)


def test_behind_the_camera_holds_the_last_pixels():
    camera = model((0, 0, 5, 0, 0, 0), (0.5, 0.0, 0.0, 0.0))
    before = (camera.u1, camera.n1)
    camera.phi = math.pi  # flips: every vertex now behind the camera
    camera.step(0.0, 0.04)
    assert camera.frame == 1 and not camera.vis1 and not camera.visible
    assert (camera.u1, camera.n1) == before


def test_pixel_noise_is_seeded_gaussian_and_rounding_gives_whole_pixels():
    def frames(seed, noise=0.5, n_frames=600, **params):
        camera = model((0, 0, 5, 0, 0, 0), pixel_noise=noise, seed=seed, **params)
        rows = []
        for k in range(n_frames):
            camera.step(k / 30, 1 / 30)
            rows.append([getattr(camera, p) for p in PIXELS])
        return np.array(rows)

    exact = frames(0, noise=0.0, n_frames=1)[0]
    a, b, c = frames(1), frames(1), frames(2)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    errors = a - exact
    assert abs(errors.mean()) < 0.03 and errors.std() == pytest.approx(0.5, rel=0.05)
    rounded = frames(1, round_pixels=True, n_frames=20)
    np.testing.assert_array_equal(rounded, np.round(rounded))
    assert np.max(np.abs(rounded - exact)) < 0.5 + 4 * 0.5


@pytest.mark.parametrize(
    "name, value", [("f", 0.0), ("width", 0), ("height", -1), ("frame_rate", 0.0), ("kx", -1.0)]
)
def test_bad_parameter_fails_initialization_naming_it(fmu, name, value):
    with pytest.raises(ModelError, match=f"parameter {name}"):
        CameraModel(**{name: value}).initialize()
    with pytest.raises(SlaveError) as error:
        simulate_single(fmu("Camera"), stop_time=0.01, start_values={name: value})
    assert "ExitInitializationMode" in str(error.value)
    assert f"parameter {name}" in str(error.value)
