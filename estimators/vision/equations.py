"""Target position and velocity estimation from the image (paper section 5, eq 37-49).

Frames (docs/contributing.md, docs/vision.md):

* inertial I: x, y horizontal, z up; body: x forward, y left, z up; ``R = Rz(psi) Ry(theta)
  Rx(phi)`` maps body to inertial coordinates;
* camera c: ``x_c = x_b``, ``y_c = -y_b``, ``z_c = -z_b`` (optical axis down), i.e.
  ``p_b = C p_c`` with ``C = diag(1, -1, -1)`` (``C = C^T = C^-1``); pixels (eq 33)
  ``u = fu X/Z + u0``, ``n = fn Y/Z + n0`` with ``fu = kx f``, ``fn = ky f``;
* virtual camera v: same origin as the camera, yaw only: ``x_v`` = heading (horizontal),
  ``y_v`` = right (horizontal), ``z_v`` = down, i.e. ``p_I = Rz(psi) C p_v``.

Virtual rotation (eq 37). A ray in the real camera, ``p_c``, is ``R C p_c`` in the inertial
frame and ``C Rz(psi)^T R C p_c = C Ry(theta) Rx(phi) C p_c`` in the virtual frame. Since
``C Rx(phi) C = Rx(phi)`` and ``C Ry(theta) C = Ry(-theta)``::

    R_vc = Ry(-theta) Rx(phi)          (p_v = R_vc p_c)

All errors are desired minus actual, refer to the camera's optical centre (5 cm below the
centre of mass; :func:`camera_to_com` shifts them to the centre of mass) and are expressed in
the inertial frame: ``ex, ey`` = target minus camera horizontally, ``ez = z_d - z_rel`` with
``z_rel`` the height of the camera above the target plane, ``(dex, dey)`` = target minus
camera horizontal velocity and ``dez = -z_rel'``. The target is assumed horizontal (its
plane parallel to the ground), as the paper does.

The estimator's parameters are one table, :class:`VisionParameters` (each field's default,
description and unit stated once; the VisionEstimator FMU's parameters are generated from it);
the camera intrinsics are :class:`estimators.parameters.CameraIntrinsics` (imported here). The
rotation and eq (8) come from :mod:`estimators.geometry`; both ``fmus`` modules are leaves (they
import only the standard library), so this package imports nothing of the FMI side.

Every function raises :class:`VisionError` for degenerate input;
:class:`estimators.vision.pipeline.VisionPipeline` (the per-frame logic of the VisionEstimator FMU,
built from these equations) turns that into ``valid = False``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..geometry import CAMERA_MOUNT, TARGET_HALF_SIDE, rotation_zyx, thrust_direction
from ..parameters import CameraIntrinsics, parameter


class VisionError(ValueError):
    """The image features cannot give an estimate (not visible, degenerate, non-finite)."""


@dataclass(frozen=True)
class VisionParameters:
    """The vision estimator's parameters (the VisionEstimator FMU's, generated from here)."""

    half_size: float = parameter(
        TARGET_HALF_SIDE, "target half side s; adjacent vertices D = 2 s (eq 49)", "m"
    )
    r_opt: float = parameter(40.0, "radius of the optimal observation circle (eq 41)", "px")
    upsilon: float = parameter(0.8, "radius-scaling factor, 0 < upsilon <= 1 (eq 41)")
    flow_method: int = parameter(0, "optic flow: 0 finite difference, 1 Kalman")
    depth_source: int = parameter(
        0,
        "depth in eq (39) and the image Jacobian: 0 eq (49), "
        "1 the altimeter minus the camera offset (Remark 1; ground target)",
    )
    kf_meas_noise: float = parameter(0.5, "Kalman: feature measurement noise std", "px")
    kf_accel_noise: float = parameter(30.0, "Kalman: feature acceleration noise std", "px/s2")
    kf_init_vel_std: float = parameter(300.0, "Kalman: initial feature rate std", "px/s")
    min_area: float = parameter(1.0, "smallest virtual feature polygon area accepted", "px2")
    z_rel_min: float = parameter(0.05, "lower clamp of the relative height", "m")
    z_rel_max: float = parameter(500.0, "upper clamp of the relative height", "m")
    max_gap: float = parameter(0.5, "longest frame interval over which flow is computed", "s")
    com_reference: bool = parameter(
        False, "refer ex, ey, z_rel, z_d to the centre of mass instead of the camera"
    )
    #: the Camera's ``cam_z`` with the opposite sign (a system binds it with factor -1)
    cam_offset: float = parameter(
        -CAMERA_MOUNT[2], "camera distance below the centre of mass", "m"
    )


DEFAULT_PARAMETERS = VisionParameters()


def virtual_rotation(phi: float, theta: float) -> np.ndarray:
    """Rotation from the real to the virtual camera frame (eq 37): ``R_vc = Ry(-theta) Rx(phi)``.

    Derivation: ``p_v = C Rz(psi)^T Rz(psi) Ry(theta) Rx(phi) C p_c`` with ``C = diag(1,-1,-1)``,
    and ``C Ry(theta) C = Ry(-theta)``, ``C Rx(phi) C = Rx(phi)``. It is the paper's
    ``R_phi_theta^t`` written in these frames.
    """
    return np.array(rotation_zyx(phi, -theta, 0.0))  # Rz(0) Ry(-theta) Rx(phi)


def reproject_virtual(u, n, phi: float, theta: float, cam: CameraIntrinsics):
    """Virtual-camera pixel coordinates of real pixel features (eq 37).

    ``m_c = ((u - u0)/fu, (n - n0)/fn, 1)`` is the ray in the real camera,
    ``m_v = R_vc m_c`` (``R_vc`` of :func:`virtual_rotation`), ``beta = 1 / m_v[2]`` and::

        vu = u0 + fu beta m_v[0],   vn = n0 + fn beta m_v[1]        (eq 37)

    Raises :class:`VisionError` if a ray does not point below the virtual image plane.

    Returns ``(vu, vn)``, arrays of the shape of ``u``.
    """
    u = np.asarray(u, dtype=float)
    n = np.asarray(n, dtype=float)
    rays = np.stack([(u - cam.u0) / cam.fu, (n - cam.n0) / cam.fn, np.ones_like(u)])
    mv = virtual_rotation(phi, theta) @ rays.reshape(3, -1)
    if not np.all(mv[2] > 1e-9):
        raise VisionError("a feature ray does not point below the virtual image plane")
    beta = 1.0 / mv[2]  # (eq 37) beta = 1 / ([0 0 1] R m)
    vu = cam.u0 + cam.fu * beta * mv[0]
    vn = cam.n0 + cam.fn * beta * mv[1]
    return vu.reshape(u.shape), vn.reshape(n.shape)


def centroid(vu, vn):
    """Feature centroid in the virtual image (eq 38): ``vug = mean(vu_i)``, ``vng = mean(vn_i)``.

    For a horizontal planar target the virtual image is a similarity image of the target
    plane (all points at the same depth), so this is exactly the image of the target's
    vertex centroid.
    """
    return float(np.mean(vu)), float(np.mean(vn))  # (eq 38)


def relative_height(vu, vn, D: float, cam: CameraIntrinsics, pairs=None) -> float:
    """Height of the camera above the target plane by model matching (eq 49).

    For two target points of known real distance ``D`` at the same depth::

        z = f D / sqrt(((u_i - u_j)/kx)^2 + ((n_i - n_j)/ky)^2)                (eq 49)

    evaluated in the VIRTUAL image: its plane is parallel to the (horizontal) target, so all
    target points share the depth ``z`` and (49) is exact at any roll and pitch (in the real,
    tilted image it is not). The default ``pairs`` are the square's adjacent vertices
    1-2, 2-3, 3-4, 4-1 (D = 2 half_size apart); the estimate is
    ``z = f D * npairs / sum(distance_k)``.
    """
    vu = np.asarray(vu, dtype=float)
    vn = np.asarray(vn, dtype=float)
    k = len(vu)
    if pairs is None:
        pairs = [(i, (i + 1) % k) for i in range(k)]
    i, j = np.asarray(pairs).T
    # metric image-plane distances ((u_i-u_j)/kx, (n_i-n_j)/ky), divided by f: f cancels
    d = np.hypot((vu[i] - vu[j]) / cam.fu, (vn[i] - vn[j]) / cam.fn)
    total = float(np.sum(d))
    if not (math.isfinite(total) and total > 0.0) or np.min(d) <= 1e-12:
        raise VisionError("coincident features: no relative height")
    return D * len(d) / total  # (eq 49) z = f D / |p_i - p_j|


def horizontal_errors(vug: float, vng: float, z_rel: float, psi: float, cam: CameraIntrinsics):
    """Horizontal position errors, target minus camera, in the inertial frame (eq 39).

    In the virtual frame (``x_v`` heading, ``y_v`` right)::

        ex_v = z (vug - u0) / fu,   ey_v = z (vng - n0) / fn                   (eq 39)

    and in the inertial frame (``p_I = Rz(psi) C p_v``, C = diag(1, -1, -1))::

        ex = cos(psi) ex_v + sin(psi) ey_v,   ey = sin(psi) ex_v - cos(psi) ey_v
    """
    exv = z_rel * (vug - cam.u0) / cam.fu  # (eq 39) ex = z (u_g - u0) / f
    eyv = z_rel * (vng - cam.n0) / cam.fn  # (eq 39) ey = z (n_g - n0) / f
    c, s = math.cos(psi), math.sin(psi)
    return c * exv + s * eyv, s * exv - c * eyv


def target_radius(vu, vn, vug: float, vng: float) -> float:
    """Radius of the circle about the centroid through the farthest feature (eq 40) [px]:
    ``r_trg = max_i sqrt((vu_i - vug)^2 + (vn_i - vng)^2)``."""
    return float(np.max(np.hypot(np.asarray(vu) - vug, np.asarray(vn) - vng)))  # (eq 40)


def desired_height(r_trg: float, z_rel: float, r_opt: float, upsilon: float) -> float:
    """Desired height above the target (eq 41-43).

    ``r_d = upsilon r_opt`` (41) and ``r_d = f d_trg / z_d`` (42), with ``f d_trg = r_trg z``
    from the current image, give ``z_d = r_trg z / (upsilon r_opt)`` (43).
    """
    return r_trg * z_rel / (upsilon * r_opt)  # (eq 43)


def image_jacobian(vu, vn, z_rel: float, cam: CameraIntrinsics):
    """Image Jacobian of the virtual features (eq 46-47, derived in these frames).

    With ``P_v = C Rz(psi)^T (P_I - O)`` (target point relative to the camera, virtual
    frame), ``P_v' = dV + psi' (-Y, X, 0)`` where ``dV = C Rz(psi)^T (V_p - V_c)`` (target
    minus camera velocity, virtual frame), and ``u = u0 + fu X/Z``, ``n = n0 + fn Y/Z``::

        vu' = (1/Z) [fu, 0, -(vu-u0)] dV - (fu/fn) (vn - n0) psi'
        vn' = (1/Z) [0, fn, -(vn-n0)] dV + (fn/fu) (vu - u0) psi'           (eq 46-47)

    i.e. ``p' = A dV / Z + B psi'``. The translational part is the negative of the printed
    (46) (there dV = V_c - V_p), the yaw part has the opposite sign too (z_v down here).

    Returns ``A`` (shape (2N, 3), rows u1, n1, u2, n2, ...) and ``B`` (shape (2N,)).
    """
    ub = np.asarray(vu, dtype=float) - cam.u0
    nb = np.asarray(vn, dtype=float) - cam.n0
    N = len(ub)
    A = np.zeros((2 * N, 3))
    A[0::2, 0] = cam.fu
    A[0::2, 2] = -ub
    A[1::2, 1] = cam.fn
    A[1::2, 2] = -nb
    B = np.empty(2 * N)
    B[0::2] = -(cam.fu / cam.fn) * nb
    B[1::2] = (cam.fn / cam.fu) * ub
    return A, B


def velocity_errors(vu, vn, dvu, dvn, z_rel, psi, psi_dot, cam: CameraIntrinsics):
    """Velocity errors, target minus camera, in the inertial frame (eq 48).

    ``dV = Z A^+ (p' - B psi')`` (Moore-Penrose pseudo-inverse of the stacked Jacobian of
    :func:`image_jacobian`, yaw-rate part removed), then ``(dex, dey, dez) = Rz(psi) C dV``::

        dex = cos(psi) dVx + sin(psi) dVy,  dey = sin(psi) dVx - cos(psi) dVy,  dez = -dVz

    ``dez = -dVz = -z_rel'`` (the vertical error rate with z_d slowly varying). ``vu, vn``
    and ``z_rel, psi`` must refer to the same instant as the rates ``dvu, dvn``.
    """
    A, B = image_jacobian(vu, vn, z_rel, cam)
    pdot = np.empty(A.shape[0])
    pdot[0::2] = dvu
    pdot[1::2] = dvn
    dV = z_rel * (np.linalg.pinv(A) @ (pdot - B * psi_dot))  # (eq 48) dV = z A^+ (p' - B psi')
    if not np.all(np.isfinite(dV)):
        raise VisionError("velocity errors not finite")
    c, s = math.cos(psi), math.sin(psi)
    return c * dV[0] + s * dV[1], s * dV[0] - c * dV[1], -dV[2]


def polygon_area(vu, vn) -> float:
    """Absolute shoelace area of the feature polygon (in the order given) [px^2]."""
    x = np.asarray(vu, dtype=float)
    y = np.asarray(vn, dtype=float)
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def camera_to_com(ex, ey, z_rel, z_d, phi, theta, psi, offset):
    """Shift camera-referenced errors to the centre of mass.

    The camera sits at ``(0, 0, -offset)`` in the body frame, so the centre of mass is at
    ``O + offset R e_z`` with ``R e_z = (ux, uy, uz)`` of eq (8). Target minus CoM is
    ``ex - offset ux``, ``ey - offset uy``; the CoM's height above the target is
    ``z_rel + offset uz``; the desired CoM height is ``z_d + offset`` (level hover).
    """
    ux, uy, uz = thrust_direction(phi, theta, psi)  # (eq 8)
    return ex - offset * ux, ey - offset * uy, z_rel + offset * uz, z_d + offset
