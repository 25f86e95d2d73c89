"""The camera's footprint on the ground (section 4.2, from geometry instead of the garbled
eq 34-35; docs/camera_and_target.md, "Coverage area"): what the Camera computes from its true
pose, and the MissionGuidance from the estimated attitude and the altimeter (its no-descent
rule: no truth in the loop).

The rays through the four image corners (0, 0), (width, 0), (width, height), (0, height),

    d = R_c ((u - u0) / (kx f), (n - n0) / (ky f), 1)

are intersected with the ground z = 0, ``G = O_c - (O_c,z / d_z) d`` (R_c: the camera axes as
columns in the inertial frame, O_c the camera origin). The footprint's extents along the UAV
heading h = (cos psi, sin psi) and its right axis (sin psi, -cos psi) are dx_cov, dy_cov, and
the radius of the circle inscribed in it is ``r_cca = min(dx_cov, dy_cov) / 2`` (eq 36). At
level attitude dx_cov = 2 z tan(fov/2) with tan(fov/2) = width / (2 kx f), dy_cov likewise
with the height. The footprint is unbounded (no corners) when the camera is not above the
ground or a corner ray does not point down (the horizon in the image).
"""

from __future__ import annotations

import math

from ..geometry import apply, matmul, rotation_zyx
from ..parameters import CameraIntrinsics

#: the camera axes in the body frame with zero mount angles: x_cam = x_body, y_cam = -y_body,
#: z_cam = -z_body (optical axis down)
FLIP = ((1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, -1.0))


def corners(rc, oc, cam: CameraIntrinsics) -> list[tuple[float, float]]:
    """The image corners' rays intersected with z = 0: four (x, y), or [] if unbounded."""
    if oc[2] <= 0.0:
        return []
    out = []
    fu, fn = cam.kx * cam.f, cam.ky * cam.f
    for u, n in ((0, 0), (cam.width, 0), (cam.width, cam.height), (0, cam.height)):
        d = apply(rc, ((u - cam.u0) / fu, (n - cam.n0) / fn, 1.0))
        if d[2] >= -1e-9:
            return []
        s = -oc[2] / d[2]
        out.append((oc[0] + s * d[0], oc[1] + s * d[1]))
    return out


def extents(points, psi: float) -> tuple[float, float]:
    """(dx_cov, dy_cov): the footprint's extents along the heading and the right axis."""
    cp, sp = math.cos(psi), math.sin(psi)
    along = [cp * gx + sp * gy for gx, gy in points]  # heading axis (cos psi, sin psi)
    right = [sp * gx - cp * gy for gx, gy in points]  # right axis (sin psi, -cos psi)
    return max(along) - min(along), max(right) - min(right)  # (eq 35, from geometry)


def inscribed_radius(
    phi: float, theta: float, psi: float, height: float, mount, cam: CameraIntrinsics
) -> float:
    """r_cca (eq 36) of a camera on a UAV at roll, pitch, yaw ``phi theta psi`` whose centre of
    mass is ``height`` above the ground; ``mount`` = (cam_x, cam_y, cam_z, R_mount), R_mount the
    camera axes in the body frame (``FLIP`` for a camera looking straight down). 0 when the
    footprint is unbounded."""
    r = rotation_zyx(phi, theta, psi)
    off = apply(r, mount[:3])
    points = corners(matmul(r, mount[3]), (off[0], off[1], height + off[2]), cam)
    return 0.5 * min(extents(points, psi)) if points else 0.0
