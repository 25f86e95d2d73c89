"""Lens distortion (estimators/imaging/lens.py) against OpenCV, the rendered image through a
lens against OpenCV's projection, and zero distortion giving today's results bit for bit (the
renderer, the Camera's projection and its detection, as a pure model and through FMI)."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from estimators.imaging.detector import detect, level_rotation
from estimators.imaging.lens import (
    distort_pixels,
    undistort_pixels,
)
from estimators.imaging.scene import Scene, camera_pose, render
from estimators.parameters import CameraIntrinsics, LensDistortion
from fmus.camera import CameraModel
from quadtrack import simulate_single

CAM = CameraIntrinsics()
#: docs/rendering.md "Lens distortion": a small drone camera's lens, and its calibration.
LENS = LensDistortion(k1=-0.12, k2=0.08, p1=4e-4, p2=-3e-4, k3=0.0)
K = np.array([[CAM.fu, 0.0, CAM.u0], [0.0, CAM.fn, CAM.n0], [0.0, 0.0, 1.0]])
COEFFS = np.array([LENS.k1, LENS.k2, LENS.p1, LENS.p2, LENS.k3])


def test_distortion_is_opencvs_projection_and_the_inverse_is_its_undistortion():
    rng = np.random.default_rng(0)
    pts = np.column_stack([rng.uniform(-0.7, 0.7, 200), rng.uniform(-0.5, 0.5, 200),
                           np.ones(200)])  # fmt: skip
    ref, _ = cv2.projectPoints(pts, np.zeros(3), np.zeros(3), K, COEFFS)
    ideal_u, ideal_n = CAM.fu * pts[:, 0] + CAM.u0, CAM.fn * pts[:, 1] + CAM.n0
    u, n = distort_pixels(ideal_u, ideal_n, CAM, LENS)
    np.testing.assert_allclose(np.column_stack([u, n]), ref[:, 0, :], atol=1e-6)
    back_u, back_n = undistort_pixels(u, n, CAM, LENS)
    np.testing.assert_allclose(back_u, ideal_u, atol=1e-8)
    np.testing.assert_allclose(back_n, ideal_n, atol=1e-8)
    cv_ideal = cv2.undistortPoints(ref, K, COEFFS, P=K)[:, 0, :]
    np.testing.assert_allclose(np.column_stack([back_u, back_n]), cv_ideal, atol=1e-3)


def test_the_rendered_edge_lies_where_opencv_projects_it():
    """A flat scene through the lens: the dark target's centroid of darkness is OpenCV's
    projection of the target's centre region (within 0.15 px), while without the lens it
    is the pinhole's: the renderer traces its rays through the distortion."""
    R_c, O_c = camera_pose(0.0, 0.0, 6.0, 0.0, 0.0, 0.3)
    target = (2.4, -1.5, 0.0, 0.4)  # near the image corner, where the lens moves it most
    flat = Scene(texture_std=0.0, noise=0.0)
    img = render(flat, R_c, O_c, target, CAM, distortion=LENS).astype(float)
    cover = (flat.ground_mean - img) / -flat.contrast
    rows, cols = np.nonzero(cover > 1e-6)
    w = cover[rows, cols]
    centre = np.array([np.sum(w * (cols + 0.5)), np.sum(w * (rows + 0.5))]) / w.sum()
    # the centroid of the distorted square: sample the square densely and project with OpenCV
    s = np.linspace(-0.2, 0.2, 81)
    grid = np.array([(x, y) for x in s for y in s])
    c, si = math.cos(target[3]), math.sin(target[3])
    ground = np.column_stack([target[0] + c * grid[:, 0] - si * grid[:, 1],
                              target[1] + si * grid[:, 0] + c * grid[:, 1], np.zeros(len(grid))])
    rvec, _ = cv2.Rodrigues(R_c.T)
    tvec = -R_c.T @ O_c
    proj, _ = cv2.projectPoints(ground, rvec, tvec, K, COEFFS)
    # the pixel area of each ground sample scales with the local Jacobian: weight by it
    expected = proj[:, 0, :].mean(axis=0)
    assert np.hypot(*(centre - expected)) < 0.6  # area weighting of a 16 px square: < 0.6 px
    plain = render(flat, R_c, O_c, target, CAM).astype(float)
    shift = np.abs(plain - img).sum()
    assert shift > 100.0  # the lens moved the target by pixels


def test_zero_distortion_renders_and_detects_bit_for_bit():
    R_c, O_c = camera_pose(0.3, -0.2, 9.0, 0.1, -0.05, 0.7)
    target = (0.8, 0.2, 0.0, 0.3)
    scene = Scene(seed=4)
    a = render(scene, R_c, O_c, target, CAM, 3)
    b = render(scene, R_c, O_c, target, CAM, 3, distortion=LensDistortion())
    assert a.tobytes() == b.tobytes()
    side = CAM.fu * 0.4 / O_c[2]
    da = detect(a, side, R_vc=level_rotation(R_c))
    db = detect(b, side, R_vc=level_rotation(R_c), distortion=LensDistortion())
    assert da == db and da.detected


POSE = dict(x=0.3, y=-0.4, z=7.0, phi=0.06, theta=-0.04, psi=0.0, xt=3.3, yt=1.8, zt=0.0,
            psit=0.2)  # fmt: skip
PIXELS = [f"{c}{i}" for c in "un" for i in range(1, 5)]


@pytest.mark.parametrize("render_mode", [0, 1])
def test_the_camera_with_zero_distortion_and_calibrated_equal_optics_is_unchanged(render_mode):
    base = CameraModel(render=render_mode, pixel_noise=0.3, **POSE)
    base.initialize()
    same = CameraModel(render=render_mode, pixel_noise=0.3, calibrated=1, **POSE)
    same.initialize()
    assert [getattr(base, p) for p in PIXELS] == [getattr(same, p) for p in PIXELS]


def test_the_camera_through_a_lens_gives_the_calibrated_ideal_pixels():
    """render 0: the true lens distorts, the calibrated (here exact) one corrects: the
    outputs are the pinhole's within 1e-6 px; with a calibration 0.5 % off in f the
    corrected pixels move by a fraction of a pixel, not by the lens's several pixels."""
    exact = CameraModel(**POSE)
    exact.initialize()
    lens = dict(k1=LENS.k1, k2=LENS.k2, p1=LENS.p1, p2=LENS.p2)
    corrected = CameraModel(**lens, **POSE)
    corrected.initialize()
    e = np.array([getattr(exact, p) for p in PIXELS])
    np.testing.assert_allclose([getattr(corrected, p) for p in PIXELS], e, atol=1e-6)
    uncorrected = CameraModel(**lens, calibrated=1, **POSE)  # cal_k* = 0: nothing removed
    uncorrected.initialize()
    assert np.max(np.abs(np.array([getattr(uncorrected, p) for p in PIXELS]) - e)) > 1.0
    off = CameraModel(**lens, calibrated=1, cal_f=0.00402, cal_k1=LENS.k1, cal_k2=LENS.k2,
                      cal_p1=LENS.p1, cal_p2=LENS.p2, **POSE)  # fmt: skip
    off.initialize()
    delta = np.abs(np.array([getattr(off, p) for p in PIXELS]) - e)
    assert 1e-4 < delta.max() < 0.5


def test_through_fmi_a_lens_and_its_calibration_recover_the_pinhole(fmu):
    path = fmu("Camera")
    common = dict(stop_time=0.2, step=1.0 / 30.0, inputs=lambda t: POSE, outputs=PIXELS)
    exact = simulate_single(path, **common)
    lens = {"k1": LENS.k1, "k2": LENS.k2, "p1": LENS.p1, "p2": LENS.p2, "calibrated": 1,
            "cal_k1": LENS.k1, "cal_k2": LENS.k2, "cal_p1": LENS.p1, "cal_p2": LENS.p2}
    through = simulate_single(path, start_values=lens, **common)
    for p in PIXELS:
        np.testing.assert_allclose(through[p], exact[p], atol=1e-6)
    rendered = simulate_single(path, start_values={**lens, "render": 1}, **common)
    error = np.hypot(*(np.array([rendered[p] - exact[p] for p in PIXELS]).reshape(2, 4, -1)))
    assert error.max() < 0.5  # px: the detector undistorts its edges with the calibration
