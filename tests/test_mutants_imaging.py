"""The lens and the projection where the other tests leave a one-line error unseen
(tools/mutation.py): a sixth-order radial term (k3 != 0), an anisotropic camera (fu != fn,
u0 != n0) and the ideal-pixel map, each against OpenCV's camera model."""

from __future__ import annotations

import cv2
import numpy as np

from estimators.imaging.lens import (
    distort_normalised,
    distort_pixels,
    ideal_map,
    undistort_normalised,
    undistort_pixels,
)
from estimators.parameters import CameraIntrinsics, LensDistortion

#: a wide lens with every term, k3 among them
WIDE = LensDistortion(k1=-0.21, k2=0.09, p1=6e-4, p2=-4e-4, k3=-0.03)
#: fu = 500 px, fn = 450 px, the principal point off centre; a small image for the map
CAM = CameraIntrinsics(f=0.004, kx=125000.0, ky=112500.0, u0=83.0, n0=58.0, width=160,
                       height=120)  # fmt: skip


def matrix(cam):
    return np.array([[cam.fu, 0.0, cam.u0], [0.0, cam.fn, cam.n0], [0.0, 0.0, 1.0]])


def coefficients(d):
    return np.array([d.k1, d.k2, d.p1, d.p2, d.k3])


def cv_undistort(points, K, coeffs, P=None):
    """OpenCV's iterative undistortion to convergence (OpenCV 4's undistortPointsIter, or 5's
    undistortPoints with the criteria)."""
    criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 200, 1e-15)
    points = np.asarray(points, dtype=float).reshape(-1, 1, 2)
    if hasattr(cv2, "undistortPointsIter"):
        return cv2.undistortPointsIter(points, K, coeffs, None, P, criteria)[:, 0, :]
    return cv2.undistortPoints(points, K, coeffs, None, None, P, criteria)[:, 0, :]


def points(count=300, seed=0):
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-0.8, 0.8, count), rng.uniform(-0.6, 0.6, count)])


def test_the_sixth_order_term_distorts_as_opencv():
    xy = points()
    ref, _ = cv2.projectPoints(np.column_stack([xy, np.ones(len(xy))]), np.zeros(3),
                               np.zeros(3), np.eye(3), coefficients(WIDE))  # fmt: skip
    xd, yd = distort_normalised(xy[:, 0], xy[:, 1], WIDE)
    np.testing.assert_allclose(np.column_stack([xd, yd]), ref[:, 0, :], rtol=0, atol=1e-12)
    # k3 matters here: without it the corners move by up to 1e-3 (0.5 px at fu = 500 px)
    no_k3 = LensDistortion(k1=WIDE.k1, k2=WIDE.k2, p1=WIDE.p1, p2=WIDE.p2, k3=0.0)
    assert np.max(np.abs(distort_normalised(xy[:, 0], xy[:, 1], no_k3)[0] - xd)) > 5e-4


def test_the_sixth_order_term_is_undone_as_opencv_undoes_it():
    xy = points(seed=1) * 0.8
    xd, yd = distort_normalised(xy[:, 0], xy[:, 1], WIDE)
    x, y = undistort_normalised(xd, yd, WIDE)
    np.testing.assert_allclose(np.column_stack([x, y]), xy, rtol=0, atol=1e-10)
    cv = cv_undistort(np.column_stack([xd, yd]), np.eye(3), coefficients(WIDE))
    np.testing.assert_allclose(np.column_stack([x, y]), cv, rtol=0, atol=1e-9)


def test_pixels_through_an_anisotropic_camera_are_opencvs():
    xy = points(seed=2)
    ideal_u, ideal_n = CAM.fu * xy[:, 0] + CAM.u0, CAM.fn * xy[:, 1] + CAM.n0
    ref, _ = cv2.projectPoints(np.column_stack([xy, np.ones(len(xy))]), np.zeros(3),
                               np.zeros(3), matrix(CAM), coefficients(WIDE))  # fmt: skip
    u, n = distort_pixels(ideal_u, ideal_n, CAM, WIDE)
    np.testing.assert_allclose(np.column_stack([u, n]), ref[:, 0, :], rtol=0, atol=1e-9)
    back_u, back_n = undistort_pixels(u, n, CAM, WIDE)
    np.testing.assert_allclose(np.column_stack([back_u, back_n]),
                               np.column_stack([ideal_u, ideal_n]), rtol=0, atol=1e-7)


def test_the_ideal_map_is_opencvs_undistortion_of_every_pixel_centre():
    iu, inn = ideal_map(CAM, WIDE)
    assert iu.shape == inn.shape == (CAM.height, CAM.width) and not iu.flags.writeable
    centres = np.stack(np.meshgrid(np.arange(CAM.width) + 0.5, np.arange(CAM.height) + 0.5),
                       axis=-1).reshape(-1, 1, 2)  # fmt: skip
    K = matrix(CAM)
    cv = cv_undistort(centres, K, coefficients(WIDE), P=K).reshape(CAM.height, CAM.width, 2)
    np.testing.assert_allclose(iu, cv[..., 0], rtol=0, atol=1e-6)
    np.testing.assert_allclose(inn, cv[..., 1], rtol=0, atol=1e-6)
