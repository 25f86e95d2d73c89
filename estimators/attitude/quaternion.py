"""Unit quaternions of the body-to-inertial rotation, in plain floats (``math`` only).

``q = (w, x, y, z)`` with ``R(q)`` the rotation of estimators.geometry (body -> inertial,
z up), so that for the ZYX Euler angles ``q = q_z(psi) q_y(theta) q_x(phi)``::

    R(q) = [[1 - 2(y^2 + z^2), 2(x y - w z),     2(x z + w y)],
            [2(x y + w z),     1 - 2(x^2 + z^2), 2(y z - w x)],
            [2(x z - w y),     2(y z + w x),     1 - 2(x^2 + y^2)]]

The kinematics ``q' = q (0, omega) / 2`` with omega the body rate are integrated over a step
with omega held, exactly: ``q <- q exp(omega h / 2)``, the increment a rotation by ``|omega| h``
about ``omega`` (:func:`integrate`).
"""

from __future__ import annotations

import math

Quaternion = tuple[float, float, float, float]


def from_euler(phi: float, theta: float, psi: float) -> Quaternion:
    """``q_z(psi) q_y(theta) q_x(phi)``: the quaternion of R = Rz(psi) Ry(theta) Rx(phi)."""
    cf, sf = math.cos(0.5 * phi), math.sin(0.5 * phi)
    ct, st = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cp, sp = math.cos(0.5 * psi), math.sin(0.5 * psi)
    return (
        cf * ct * cp + sf * st * sp,
        sf * ct * cp - cf * st * sp,
        cf * st * cp + sf * ct * sp,
        cf * ct * sp - sf * st * cp,
    )


def to_euler(q: Quaternion) -> tuple[float, float, float]:
    """ZYX Euler angles (phi, theta, psi) of ``q``: psi in (-pi, pi], theta in [-pi/2, pi/2]."""
    w, x, y, z = q
    sin_theta = 2.0 * (w * y - x * z)
    sin_theta = 1.0 if sin_theta > 1.0 else (-1.0 if sin_theta < -1.0 else sin_theta)
    return (
        math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y)),
        math.asin(sin_theta),
        math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)),
    )


def rotation(q: Quaternion):
    """``R(q)`` as a tuple of rows (body -> inertial)."""
    w, x, y, z = q
    return (
        (1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)),
        (2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)),
        (2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)),
    )


def integrate(q: Quaternion, wx: float, wy: float, wz: float, h: float) -> Quaternion:
    """``q exp((0, omega) h / 2)``, normalised: the rotation over ``h`` at the body rate
    omega held (exact for a constant omega)."""
    norm = math.sqrt(wx * wx + wy * wy + wz * wz)
    half = 0.5 * norm * h
    if half < 1e-9:  # sin(half) / norm = h / 2 to far below rounding
        c, k = 1.0, 0.5 * h
    else:
        c, k = math.cos(half), math.sin(half) / norm
    dw, dx, dy, dz = c, k * wx, k * wy, k * wz
    w, x, y, z = q
    qw = w * dw - x * dx - y * dy - z * dz
    qx = w * dx + x * dw + y * dz - z * dy
    qy = w * dy - x * dz + y * dw + z * dx
    qz = w * dz + x * dy - y * dx + z * dw
    n = 1.0 / math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    return qw * n, qx * n, qy * n, qz * n
