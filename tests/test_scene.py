"""Tests of estimators.imaging.scene: geometry against the Camera model, anti-aliasing as area
coverage, the pixel-centre convention, reproducibility, sky and degenerate poses, decoys."""

from __future__ import annotations

import math

import numpy as np
import pytest

from estimators.imaging.scene import (
    Decoy,
    Scene,
    camera_pose,
    gaussian_blur,
    place_decoys,
    plane_homography,
    project_points,
    render,
    target_vertices,
)
from estimators.vision.equations import CameraIntrinsics
from fmus.camera import CameraModel

CAM = CameraIntrinsics()
DEG = math.pi / 180.0
#: A flat ground, no noise: the image is exactly ground_mean + coverage * contrast.
FLAT = Scene(texture_std=0.0, noise=0.0)


def camera_model(pose, target):
    names = ("x", "y", "z", "phi", "theta", "psi", "xt", "yt", "zt", "psit")
    camera = CameraModel(**dict(zip(names, (*pose, *target))))
    camera.initialize()
    return camera


@pytest.mark.parametrize(
    "pose, target",
    [
        ((0.0, 0.0, 6.0, 0.0, 0.0, 0.0), (0.3, -0.2, 0.0, 0.4)),
        ((1.0, -2.0, 12.0, 10 * DEG, -15 * DEG, 2.0), (2.0, -1.0, 0.0, -1.0)),
        ((-3.0, 4.0, 4.5, -12 * DEG, 8 * DEG, -2.5), (-3.2, 4.4, 0.1, 3.0)),
    ],
)
def test_pose_and_projection_agree_with_the_camera_model(pose, target):
    camera = camera_model(pose, target)
    R_c, O_c = camera_pose(*pose)
    rc_ref, oc_ref = camera.pose()
    np.testing.assert_allclose(R_c, np.array(rc_ref), atol=1e-12)
    np.testing.assert_allclose(O_c, np.array(oc_ref), atol=1e-12)
    np.testing.assert_allclose(target_vertices(target, 0.2), np.array(camera.vertices()))
    u, n, _ = project_points(R_c, O_c, target_vertices(target, 0.2), CAM)
    np.testing.assert_allclose(u, [getattr(camera, f"u{i}") for i in range(1, 5)], atol=1e-9)
    np.testing.assert_allclose(n, [getattr(camera, f"n{i}") for i in range(1, 5)], atol=1e-9)


def test_plane_homography_maps_ground_points_to_their_pixels():
    R_c, O_c = camera_pose(0.5, 0.2, 7.0, 0.1, -0.2, 0.7)
    H = plane_homography(R_c, O_c, 0.0, CAM)
    pts = np.array([[0.0, 0.0, 0.0], [1.0, -0.5, 0.0], [-2.0, 1.5, 0.0]])
    u, n, Z = project_points(R_c, O_c, pts, CAM)
    p = np.column_stack([pts[:, :2], np.ones(3)]) @ H.T
    np.testing.assert_allclose(p[:, 2], Z)
    np.testing.assert_allclose(p[:, 0] / p[:, 2], u)
    np.testing.assert_allclose(p[:, 1] / p[:, 2], n)


def test_image_shape_dtype_and_row_column_convention():
    R_c, O_c = camera_pose(0.0, 0.0, 5.0, 0.0, 0.0, 0.0)
    # target 1 m ahead (+x = +u) of the point below the camera: right of centre, same row
    img = render(FLAT, R_c, O_c, (1.0, 0.0, 0.0, 0.0), CAM)
    assert img.shape == (480, 640) and img.dtype == np.uint8
    dark = np.argwhere(img < FLAT.ground_mean + FLAT.contrast / 2)
    centre_row, centre_col = dark.mean(axis=0)
    u_expected = CAM.fu * 1.0 / (5.0 - 0.05) + CAM.u0
    assert centre_col + 0.5 == pytest.approx(u_expected, abs=0.05)
    assert centre_row + 0.5 == pytest.approx(CAM.n0, abs=0.05)


def test_coverage_sums_to_the_projected_area():
    """Anti-aliasing is area coverage: sum of coverage = shoelace area of the projection."""
    for pose, target in [
        ((0.0, 0.0, 6.0, 0.0, 0.0, 0.3), (0.31, -0.17, 0.0, 0.4)),
        ((0.0, 0.0, 9.0, 12 * DEG, -9 * DEG, 1.0), (0.8, 1.1, 0.0, -0.7)),
        ((0.0, 0.0, 22.0, -15 * DEG, 10 * DEG, -2.0), (-3.0, 2.0, 0.0, 2.2)),
    ]:
        R_c, O_c = camera_pose(*pose)
        img = render(FLAT, R_c, O_c, target, CAM).astype(float)
        coverage = (FLAT.ground_mean - img) / -FLAT.contrast
        u, n, _ = project_points(R_c, O_c, target_vertices(target, 0.2), CAM)
        area = 0.5 * abs(np.sum(u * np.roll(n, -1) - np.roll(u, -1) * n))
        assert coverage.sum() == pytest.approx(area, rel=0.004, abs=0.3)


def test_a_vertical_edge_is_a_one_pixel_ramp_at_its_subpixel_position():
    """Pixel col i covers u in [i, i+1): an edge at u = e gives col floor(e) the coverage
    (floor(e) + 1 - e) on the target side."""
    z, xt = 5.05, 0.0  # camera origin at 5 m, a nadir view
    R_c, O_c = camera_pose(0.0, 0.0, z, 0.0, 0.0, 0.0)
    img = render(FLAT, R_c, O_c, (xt, 0.0, 0.0, 0.0), CAM).astype(float)
    coverage = (FLAT.ground_mean - img) / -FLAT.contrast
    # the target's right edge (x = +0.2) is at u = fu * 0.2 / 5 + u0 = 340.0; left 300.0
    row = coverage[240]
    assert row[299] == pytest.approx(0.0, abs=0.01) and row[300] == pytest.approx(1.0, abs=0.01)
    assert row[339] == pytest.approx(1.0, abs=0.01) and row[340] == pytest.approx(0.0, abs=0.01)
    img2 = render(FLAT, R_c, O_c, (0.0025, 0.0, 0.0, 0.0), CAM).astype(float)  # +0.25 px
    row2 = (FLAT.ground_mean - img2[240]) / -FLAT.contrast
    assert row2[300] == pytest.approx(0.75, abs=0.01)
    assert row2[340] == pytest.approx(0.25, abs=0.01)


def test_same_inputs_same_bytes_and_the_noise_depends_on_the_frame():
    scene = Scene(seed=3, decoys=place_decoys(3, (0.0, 0.0), 4), blur=0.7)
    R_c, O_c = camera_pose(0.2, 0.1, 8.0, 0.1, -0.05, 0.4)
    target = (0.3, 0.2, 0.0, 0.5)
    a = render(scene, R_c, O_c, target, CAM, frame_index=5)
    b = render(scene, R_c.copy(), O_c.copy(), target, CAM, frame_index=5)
    assert a.tobytes() == b.tobytes()
    c = render(scene, R_c, O_c, target, CAM, frame_index=6)
    assert a.tobytes() != c.tobytes()
    quiet = render(Scene(seed=3, decoys=scene.decoys, blur=0.7, noise=0.0), R_c, O_c, target)
    noise = a.astype(float) - quiet
    assert 1.7 < noise.std() < 2.4 and abs(noise.mean()) < 0.05
    other = render(Scene(seed=4), R_c, O_c, target, CAM, frame_index=5)
    assert other.tobytes() != a.tobytes()


def test_sky_above_the_horizon_and_degenerate_poses():
    scene = Scene(noise=0.0)
    # nose up by 70 deg: the forward (+u) side of the image sees the sky beyond the horizon
    R_c, O_c = camera_pose(0.0, 0.0, 5.0, 0.0, -70 * DEG, 0.0)
    img = render(scene, R_c, O_c, (0.0, 0.0, 0.0, 0.0))
    assert np.all(img[:, -5:] == scene.sky) and not np.any(img[:, :5] == scene.sky)
    for R_c, O_c in [
        camera_pose(0.0, 0.0, -1.0, 0.0, 0.0, 0.0),  # below the ground
        camera_pose(0.0, 0.0, math.nan, 0.0, 0.0, 0.0),
        (np.full((3, 3), math.inf), np.zeros(3)),
    ]:
        img = render(scene, R_c, O_c, (0.0, 0.0, 0.0, 0.0))
        assert img.shape == (480, 640) and np.all(img == scene.sky)
    R_c, O_c = camera_pose(0.0, 0.0, 5.0, 0.0, 0.0, 0.0)
    img = render(scene, R_c, O_c, (math.nan, 0.0, 0.0, 0.0))
    assert np.all(img == scene.sky)
    # camera looking straight up: nothing but sky
    R_c, O_c = camera_pose(0.0, 0.0, 5.0, math.pi, 0.0, 0.0)
    assert np.all(render(scene, R_c, O_c, (0.0, 0.0, 0.0, 0.0)) == scene.sky)


def test_target_behind_or_out_of_view_leaves_the_ground_untouched():
    R_c, O_c = camera_pose(0.0, 0.0, 5.0, 0.0, 0.0, 0.0)
    empty = render(FLAT, R_c, O_c, (100.0, 0.0, 0.0, 0.0))
    assert np.all(empty == FLAT.ground_mean)
    half = render(FLAT, R_c, O_c, (3.2, 0.0, 0.0, 0.0))  # cut by the right image border
    assert np.any(half[:, -1] < FLAT.ground_mean)


def test_blur_keeps_the_mean_and_is_symmetric():
    img = np.zeros((40, 50), np.float32)
    img[20, 25] = 1.0
    out = gaussian_blur(img, 1.2)
    assert out.sum() == pytest.approx(1.0, rel=1e-5)
    np.testing.assert_allclose(out[20, 20:31], out[20, 20:31][::-1], atol=1e-7)
    np.testing.assert_allclose(out[15:26, 25], out[20, 20:31], atol=1e-7)


def test_decoys_are_seeded_keep_their_clearance_and_are_drawn():
    path = [(0.1 * k, 0.0) for k in range(20)]
    a = place_decoys(5, (1.0, 0.0), 8, (1.0, 3.0), keep_out=path, clearance=1.0)
    assert a == place_decoys(5, (1.0, 0.0), 8, (1.0, 3.0), keep_out=path, clearance=1.0)
    assert a != place_decoys(6, (1.0, 0.0), 8, (1.0, 3.0), keep_out=path, clearance=1.0)
    assert {d.kind for d in a} == {"rect", "disc"}
    for d in a:
        assert min(math.hypot(d.x - p[0], d.y - p[1]) for p in path) >= 1.0
    scene = Scene(texture_std=0.0, noise=0.0, decoys=(Decoy("disc", 0.0, 0.0, 0.0, 0.3),))
    R_c, O_c = camera_pose(0.0, 0.0, 5.05, 0.0, 0.0, 0.0)
    img = render(scene, R_c, O_c, (50.0, 0.0, 0.0, 0.0)).astype(float)
    coverage = (scene.ground_mean - img) / -scene.contrast
    assert coverage.sum() == pytest.approx(math.pi * 30.0**2, rel=0.003)  # r = 30 px
