"""The lens and the projection where the other tests leave a one-line error unseen
(tools/mutation.py): a sixth-order radial term (k3 != 0), an anisotropic camera (fu != fn,
u0 != n0) and the ideal-pixel map, each against OpenCV's camera model; random_view against a
second implementation from its docstring (scipy's rotations, OpenCV's projection); points in
and near the camera's plane."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from estimators.geometry import CAMERA_MOUNT
from estimators.geometry import TARGET_VERTEX_SIGNS as VERTEX_SIGNS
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


# -- the projection (estimators/imaging/projection.py) ------------------------------------------


def _view_by_the_docstring(rng, heights, max_tilt, half_size, margin, cam):
    """random_view written again from its docstring, scipy's rotations and OpenCV's projection:
    the draws in the docstring's order (height, tilt, direction, heading; a uniform pixel, the
    target's heading), a draw redone when the pixel's ray does not reach the ground, a vertex
    is behind the camera or nearer than ``margin`` to an edge. Also returns how many draws were
    redone for each reason."""
    redone = {"ray": 0, "behind": 0, "outside": 0}
    K = matrix(cam)
    while True:
        z = rng.uniform(*heights)
        tilt, direction = max_tilt * math.sqrt(rng.uniform()), rng.uniform(0, 2 * math.pi)
        phi, theta = tilt * math.cos(direction), tilt * math.sin(direction)
        psi = rng.uniform(-math.pi, math.pi)
        body = Rotation.from_euler("ZYX", [psi, theta, phi])
        camera = body * Rotation.from_rotvec([math.pi, 0.0, 0.0])  # axes (x, -y, -z) of the body
        O_c = np.array([0.0, 0.0, z]) + body.apply(CAMERA_MOUNT)
        u, n = rng.uniform(0, cam.width), rng.uniform(0, cam.height)
        ray = camera.apply([(u - cam.u0) / cam.fu, (n - cam.n0) / cam.fn, 1.0])
        if ray[2] >= 0:
            redone["ray"] += 1
            continue
        centre = O_c + (-O_c[2] / ray[2]) * ray
        heading = rng.uniform(-math.pi, math.pi)
        corners = np.array([[sx * half_size, sy * half_size, 0.0] for sx, sy in VERTEX_SIGNS])
        vertices = Rotation.from_euler("z", heading).apply(corners) + [centre[0], centre[1], 0.0]
        if np.any(camera.inv().apply(vertices - O_c)[:, 2] <= 0):
            redone["behind"] += 1
            continue
        rvec = camera.inv().as_rotvec()
        pixels, _ = cv2.projectPoints(vertices, rvec, -camera.inv().apply(O_c), K, None)
        uu, nn = pixels[:, 0, 0], pixels[:, 0, 1]
        if np.all((uu > margin) & (uu < cam.width - margin) & (nn > margin)
                  & (nn < cam.height - margin)):  # fmt: skip
            target = (centre[0], centre[1], 0.0, heading)
            return (phi, theta, psi), camera.as_matrix(), O_c, target, uu, nn, redone
        redone["outside"] += 1


@pytest.mark.parametrize(
    "views, options",
    [
        (60, {}),  # the defaults: 4 to 25 m, up to 20 degrees, 2 px
        (30, {"margin": 100.0}),  # a wide margin: many views redrawn at each edge
        # a camera 2 to 5 cm above the ground tilted up to 88 degrees, a 10 cm target: rays
        # over the horizon and targets partly behind the camera, both redrawn
        (10, {"heights": (0.02, 0.05), "max_tilt": math.radians(88.0), "half_size": 0.05,
              "margin": 0.5, "cam": CAM}),
    ],
    ids=["defaults", "wide margin", "grazing"],
)  # fmt: skip
def test_random_views_are_the_docstrings_draws(views, options):
    from estimators.imaging.projection import DEFAULT_CAMERA, random_view

    full = {"heights": (4.0, 25.0), "max_tilt": math.radians(20.0), "half_size": 0.2,
            "margin": 2.0, "cam": DEFAULT_CAMERA} | options  # fmt: skip
    ours, theirs = np.random.default_rng(11), np.random.default_rng(11)
    redone = dict.fromkeys(("ray", "behind", "outside"), 0)
    for _ in range(views):
        *expected, why = _view_by_the_docstring(theirs, **full)
        got = random_view(ours, **options)
        assert got[0] == pytest.approx(expected[0], abs=1e-15)
        for value, reference in zip(got[1:], expected[1:], strict=True):
            np.testing.assert_allclose(value, reference, rtol=1e-10, atol=1e-9)
        redone = {k: redone[k] + why[k] for k in redone}
    if "heights" in options:  # the case exists for its redrawn views: each reason was met
        assert min(redone.values()) > 0, redone
    else:
        assert redone["outside"] > 0


def test_points_in_the_cameras_plane_are_nan_without_a_warning_and_near_ones_projected():
    import warnings

    from estimators.imaging.projection import camera_pose, project_points

    # level: R_c = diag(1, -1, -1) exactly, so that the points in the camera's plane have a
    # depth of exactly 0. In camera coordinates: on the optical centre (0/0), in its plane off
    # centre (x/0), behind it, and 0.3 m and 0.9 m in front (depths below 1 m)
    R_c, O_c = camera_pose(0.5, -0.2, 3.0, 0.0, 0.0, 0.0)
    local = np.array([[0.0, 0.0, 0.0], [0.4, -0.1, 0.0], [0.1, 0.2, -0.5], [0.05, -0.02, 0.3],
                      [-0.3, 0.2, 0.9]])  # fmt: skip
    points = local @ R_c.T + O_c
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        u, n, Z = project_points(R_c, O_c, points, CAM)
    np.testing.assert_allclose(Z, local[:, 2], rtol=0, atol=1e-12)
    assert Z[0] == Z[1] == 0.0
    assert np.all(np.isnan(u[:3])) and np.all(np.isnan(n[:3]))
    ref, _ = cv2.projectPoints(local[3:], np.zeros(3), np.zeros(3), matrix(CAM), None)
    np.testing.assert_allclose(np.column_stack([u[3:], n[3:]]), ref[:, 0, :], rtol=0, atol=1e-9)
