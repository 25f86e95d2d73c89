"""Rigid-body kinematics shared by the models and the estimators (plain floats, ``math`` only).

Conventions (docs/conventions.md, "Frames"): inertial x, y horizontal and z up; body x forward,
y left, z up; ZYX Euler angles (phi roll, theta pitch, psi yaw) with

    R = Rz(psi) Ry(theta) Rx(phi)                                   (body -> inertial)

This is a leaf module: it imports only :mod:`math`, so ``fmus`` models and the ``estimators``
package may both import it without an import cycle, and an FMU that bundles it bundles
nothing else with it. Matrices are tuples of row tuples, vectors tuples of three floats.

The products below are written in one fixed order each: the plant, the camera and the vision
estimator depend on them to the last bit (floating-point multiplication is not associative).
For that reason :func:`rotation_zyx` and :func:`thrust_direction` evaluate the third column
of R with the factors of each product in a different order (``cos(psi) sin(theta) cos(phi)``
versus eq (8)'s ``cos(phi) sin(theta) cos(psi)``); ``tests/test_kinematics.py`` checks that
they agree to rounding.

The physical facts that several components share are stated here once, each a named
constant with its unit: the target's half side and vertices, and the camera mount. Every
default of the models and the estimators takes them from here (``tests/test_facts.py`` fails
on a second copy of either number).
"""

from __future__ import annotations

import math

_PI = math.pi
_TWO_PI = 2.0 * math.pi

#: [m] Half side ``s`` of the square ground target (section 6: vertices (+/-0.2, +/-0.2, 0) m);
#: adjacent vertices are ``D = 2 s`` apart (eq 49). The default of every parameter that
#: carries it: the GroundTarget's, the Camera's and the VisionEstimator's ``half_size``, the
#: rendered scene's (a system sets them all at once: ``target_half_side`` in docs/config.md).
TARGET_HALF_SIDE = 0.2
#: The target's vertices in its own frame in units of ``s``, paper order: 1 (+s, +s),
#: 2 (-s, +s), 3 (-s, -s), 4 (+s, -s) (eq 49 uses adjacent ones).
TARGET_VERTEX_SIGNS = ((1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0))
#: [m] The camera's optical centre in the body frame (x forward, y left, z up): 5 cm below
#: the centre of mass. The paper gives the offset (0, 0, 0.05) m with its z axis down; with
#: z_body up it is ``(cam_x, cam_y, cam_z) = (0, 0, -0.05)``. The default of the Camera's
#: ``cam_x cam_y cam_z`` and of the VisionEstimator's ``cam_z``.
CAMERA_MOUNT = (0.0, 0.0, -0.05)


def target_vertices(xt: float, yt: float, zt: float, psit: float, half_side: float):
    """The target's four vertices in the inertial frame, paper order (a list of three-float
    tuples): the target frame is rotated by ``psit`` about z and centred at (xt, yt, zt)::

        P_i = (xt, yt, zt) + Rz(psit) (sx_i s, sy_i s, 0)      (sx_i, sy_i) = TARGET_VERTEX_SIGNS
    """
    c, s = math.cos(psit), math.sin(psit)
    h = half_side
    return [
        (xt + h * (c * sx - s * sy), yt + h * (s * sx + c * sy), zt)
        for sx, sy in TARGET_VERTEX_SIGNS
    ]


def thrust_direction(phi: float, theta: float, psi: float) -> tuple[float, float, float]:
    """Third column of R: the body z axis (the thrust direction), inertial frame (eq 8).

    ::

        ux = cos(phi) sin(theta) cos(psi) + sin(psi) sin(phi)
        uy = cos(phi) sin(theta) sin(psi) - sin(phi) cos(psi)
        uz = cos(phi) cos(theta)
    """
    cphi, sphi = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(theta), math.sin(theta)
    cpsi, spsi = math.cos(psi), math.sin(psi)
    return (
        cphi * sth * cpsi + spsi * sphi,  # (eq 8) ux
        cphi * sth * spsi - sphi * cpsi,  # (eq 8) uy
        cphi * cth,  # (eq 8) uz
    )


def rotation_zyx(phi: float, theta: float, psi: float):
    """R = Rz(psi) Ry(theta) Rx(phi) as a tuple of rows (its third column: eq 8)."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    return rotation_of(cf, sf, ct, st, cp, sp)


def rotation_of(cf, sf, ct, st, cp, sp):
    """:func:`rotation_zyx` from the cosines and sines of phi, theta and psi: arithmetic only,
    so that it also takes numpy arrays (one rotation per element, e.g. per recorded sample)::

        R = [[cp ct, cp st sf - sp cf, cp st cf + sp sf],
             [sp ct, sp st sf + cp cf, sp st cf - cp sf],
             [-st,   ct sf,            ct cf           ]]
    """
    # The third column is eq (8) with its products in the order Rz(psi) Ry(theta) Rx(phi)
    # multiplies out to; thrust_direction keeps the paper's order (they differ in the last
    # bit at most, and the reference outputs depend on each: docs/conventions.md).
    return (
        (cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf),
        (sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf),
        (-st, ct * sf, ct * cf),
    )


def euler_rates(phi: float, theta: float, p: float, q: float, r: float):
    """ZYX Euler angle rates from the body rates (eq 5, 7), singular at theta = +/-pi/2::

        phi'   = p + sin(phi) tan(theta) q + cos(phi) tan(theta) r
        theta' = cos(phi) q - sin(phi) r
        psi'   = (sin(phi) q + cos(phi) r) / cos(theta)

    with ``tan(theta)`` computed as ``sin(theta) / cos(theta)``.
    """
    cphi, sphi = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(theta), math.sin(theta)
    tth = sth / cth
    return (
        p + sphi * tth * q + cphi * tth * r,
        cphi * q - sphi * r,
        (sphi * q + cphi * r) / cth,
    )


def wrap_angle(a: float) -> float:
    """``a`` wrapped to [-pi, pi)."""
    return (a + _PI) % _TWO_PI - _PI


def matmul(a, b):
    """The 3 x 3 matrix product ``a b`` (tuples of rows)."""
    return tuple(
        tuple(sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)) for i in range(3)
    )


def apply(m, v):
    """The matrix-vector product ``m v`` (``m`` a tuple of rows, ``v`` three floats)."""
    return tuple(m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2] for i in range(3))


def apply_transpose(m, v):
    """``m^T v``: the coordinates of ``v`` along the columns of ``m``."""
    return tuple(m[0][j] * v[0] + m[1][j] * v[1] + m[2][j] * v[2] for j in range(3))
