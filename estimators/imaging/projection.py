"""Camera geometry of the rendered scene (numpy only): the camera pose, the pinhole
projection (eq 31-33), the plane-to-image homography and random test views.

Conventions as :mod:`estimators.imaging.scene` (docs/rendering.md): the columns of ``R_c`` are the
camera axes in the inertial frame, ``O_c`` the optical centre; ``cP = R_c^T (P - O_c)``
(eq 31), ``u = fu X/Z + u0``, ``n = fn Y/Z + n0`` (eq 32-33).
"""

from __future__ import annotations

import math

import numpy as np

from .. import geometry
from ..geometry import CAMERA_MOUNT, TARGET_HALF_SIDE, rotation_zyx
from ..vision.equations import CameraIntrinsics

#: The Camera FMU's default intrinsics (640 x 480, fu = fn = 500 px).
DEFAULT_CAMERA = CameraIntrinsics()
#: Vertex signs in the target frame, paper order (:data:`estimators.geometry.TARGET_VERTEX_SIGNS`).
VERTEX_SIGNS = geometry.TARGET_VERTEX_SIGNS
#: Smallest height of the camera above a plane for it to be drawn [m].
H_MIN = 1e-6


# -- geometry ----------------------------------------------------------------------------------


def camera_pose(x, y, z, phi, theta, psi, offset=CAMERA_MOUNT):
    """(R_c, O_c) of a camera with zero mount angles, as ``CameraModel.pose()``:
    ``R_c = R diag(1, -1, -1)``, ``O_c = (x, y, z) + R offset``, ``R = Rz(psi) Ry(theta)
    Rx(phi)`` (:func:`estimators.geometry.rotation_zyx`); ``offset``: the camera mount in the
    body frame."""
    R = np.array(rotation_zyx(phi, theta, psi))
    return R @ np.diag([1.0, -1.0, -1.0]), np.array([x, y, z], dtype=float) + R @ np.asarray(
        offset, dtype=float
    )


def intrinsic_matrix(cam: CameraIntrinsics) -> np.ndarray:
    """K = [[fu, 0, u0], [0, fn, n0], [0, 0, 1]] (eq 32-33)."""
    return np.array([[cam.fu, 0.0, cam.u0], [0.0, cam.fn, cam.n0], [0.0, 0.0, 1.0]])


def target_vertices(target_pose, half_size: float) -> np.ndarray:
    """The target's vertices (4, 3) in the inertial frame, paper order.

    ``P_i = (xt, yt, zt) + Rz(psit) (sx_i s, sy_i s, 0)``; ``target_pose = (xt, yt, zt, psit)``
    (:func:`estimators.geometry.target_vertices`).
    """
    xt, yt, zt, psit = (float(v) for v in target_pose)
    return np.array(geometry.target_vertices(xt, yt, zt, psit, half_size))


def project_points(R_c, O_c, points, cam: CameraIntrinsics = DEFAULT_CAMERA):
    """Pixels of inertial points: ``cP = R_c^T (P - O_c)`` (eq 31), ``u = fu X/Z + u0``,
    ``n = fn Y/Z + n0`` (eq 32-33). Returns ``(u, n, Z)``; ``u, n`` are NaN where ``Z <= 0``."""
    R_c = np.asarray(R_c, dtype=float)
    cp = (np.asarray(points, dtype=float) - np.asarray(O_c, dtype=float)) @ R_c  # (eq 31)
    Z = cp[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        front = Z > 0.0
        u = np.where(front, cam.fu * cp[:, 0] / Z + cam.u0, np.nan)  # (eq 32-33)
        n = np.where(front, cam.fn * cp[:, 1] / Z + cam.n0, np.nan)  # (eq 32-33)
    return u, n, Z


def plane_homography(R_c, O_c, z_plane: float, cam: CameraIntrinsics) -> np.ndarray:
    """H (3x3) with ``Z (u, n, 1) = H (x, y, 1)`` for points (x, y, z_plane) (eq 31-33).

    ``cP = R_c^T (P - O_c) = x r1 + y r2 + R_c^T ((0, 0, z_plane) - O_c)`` with ``r1, r2`` the
    first two columns of ``R_c^T``, so ``H = K [r1 r2 t]``; the third component is the depth Z.
    """
    Rt = np.asarray(R_c, dtype=float).T
    t = Rt @ (np.array([0.0, 0.0, z_plane]) - np.asarray(O_c, dtype=float))
    return intrinsic_matrix(cam) @ np.column_stack([Rt[:, 0], Rt[:, 1], t])


def valid_pose(R_c, O_c) -> bool:
    R_c = np.asarray(R_c, dtype=float)
    O_c = np.asarray(O_c, dtype=float)
    return (
        R_c.shape == (3, 3)
        and O_c.shape == (3,)
        and bool(np.all(np.isfinite(R_c)) and np.all(np.isfinite(O_c)))
    )


# -- test and benchmark views -----------------------------------------------------------------


def random_view(
    rng: np.random.Generator,
    heights=(4.0, 25.0),
    max_tilt: float = math.radians(20.0),
    half_size: float = TARGET_HALF_SIDE,
    margin: float = 2.0,
    cam: CameraIntrinsics = DEFAULT_CAMERA,
):
    """A random camera pose with the whole target in view (for tests and benchmarks).

    Camera height uniform in ``heights`` [m], tilt of magnitude ``max_tilt sqrt(U)`` in a
    uniform direction (roll and pitch), uniform heading; the target centre is the ground
    point of a uniform pixel, its heading uniform; redrawn until all four vertices are in
    front and at least ``margin`` px inside the image.

    Returns ``(phi, theta, psi), R_c, O_c, target_pose, u, n`` (``u, n`` the exact vertex
    pixels, paper order).
    """
    while True:
        z = rng.uniform(*heights)
        tilt, direction = max_tilt * math.sqrt(rng.uniform()), rng.uniform(0, 2 * math.pi)
        phi, theta = tilt * math.cos(direction), tilt * math.sin(direction)
        psi = rng.uniform(-math.pi, math.pi)
        R_c, O_c = camera_pose(0.0, 0.0, z, phi, theta, psi)
        u, n = rng.uniform(0, cam.width), rng.uniform(0, cam.height)
        ray = R_c @ np.array([(u - cam.u0) / cam.fu, (n - cam.n0) / cam.fn, 1.0])
        if ray[2] >= 0:
            continue
        ground = O_c - O_c[2] / ray[2] * ray
        target = (float(ground[0]), float(ground[1]), 0.0, rng.uniform(-math.pi, math.pi))
        uu, nn, _ = project_points(R_c, O_c, target_vertices(target, half_size), cam)
        if not np.all(np.isfinite(uu)):
            continue
        inside = (uu > margin) & (uu < cam.width - margin) & (nn > margin)
        if np.all(inside & (nn < cam.height - margin)):
            return (phi, theta, psi), R_c, O_c, target, uu, nn
