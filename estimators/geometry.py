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
"""

from __future__ import annotations

import math

_PI = math.pi
_TWO_PI = 2.0 * math.pi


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
