"""Brown-Conrady lens distortion (numpy only): apply it to ideal pinhole pixels and remove it
from raw (distorted) pixels (docs/rendering.md "Lens distortion").

The model is OpenCV's (``cv2.projectPoints`` with ``distCoeffs = (k1, k2, p1, p2, k3)``;
``tests/test_lens.py`` checks both directions against OpenCV) on the normalised coordinates
``x = (u - u0) / fu``, ``y = (n - n0) / fn`` of eq 32-33, ``r^2 = x^2 + y^2``:

    x_d = x (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x y + p2 (r^2 + 2 x^2)
    y_d = y (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y^2) + 2 p2 x y

and the raw pixel is ``u_d = fu x_d + u0``, ``n_d = fn y_d + n0``. The inverse has no closed
form: :func:`undistort_normalised` iterates the fixed point ``x = (x_d - t_x(x, y)) /
radial(x, y)`` (the tangential terms ``t`` and the radial factor at the current estimate),
which converges for the few-percent distortions of a camera's field of view.

A zero :class:`~estimators.parameters.LensDistortion` (``is_zero``) is the identity, and
every function returns its input unchanged then (bit for bit: nothing is computed).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..parameters import CameraIntrinsics, LensDistortion

#: The ideal pinhole.
NO_DISTORTION = LensDistortion()
#: Fixed-point iterations of the inverse: the error shrinks by about the distortion's relative
#: size (a few percent) per iteration, so 20 reach rounding at the image corners.
UNDISTORT_ITERATIONS = 20


def distort_normalised(x, y, d: LensDistortion):
    """``(x_d, y_d)``: the Brown-Conrady model of the module docstring on arrays or floats."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    r2 = x * x + y * y
    radial = 1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3))
    xd = x * radial + 2.0 * d.p1 * x * y + d.p2 * (r2 + 2.0 * x * x)
    yd = y * radial + d.p1 * (r2 + 2.0 * y * y) + 2.0 * d.p2 * x * y
    return xd, yd


def undistort_normalised(xd, yd, d: LensDistortion):
    """``(x, y)`` with ``distort_normalised(x, y) = (xd, yd)``: the fixed point of the module
    docstring, started at ``(xd, yd)``."""
    xd, yd = np.asarray(xd, dtype=float), np.asarray(yd, dtype=float)
    x, y = xd.copy(), yd.copy()
    for _ in range(UNDISTORT_ITERATIONS):
        r2 = x * x + y * y
        radial = 1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3))
        tx = 2.0 * d.p1 * x * y + d.p2 * (r2 + 2.0 * x * x)
        ty = d.p1 * (r2 + 2.0 * y * y) + 2.0 * d.p2 * x * y
        x, y = (xd - tx) / radial, (yd - ty) / radial
    return x, y


def distort_pixels(u, n, cam: CameraIntrinsics, d: LensDistortion):
    """Raw (distorted) pixels of ideal pinhole pixels ``(u, n)`` (eq 32-33), same ``K``."""
    if d.is_zero:
        return u, n
    xd, yd = distort_normalised((np.asarray(u) - cam.u0) / cam.fu, (np.asarray(n) - cam.n0)
                                / cam.fn, d)  # fmt: skip
    return cam.fu * xd + cam.u0, cam.fn * yd + cam.n0


def undistort_pixels(u, n, cam: CameraIntrinsics, d: LensDistortion):
    """Ideal pinhole pixels of raw pixels ``(u, n)``: the inverse of :func:`distort_pixels`."""
    if d.is_zero:
        return u, n
    x, y = undistort_normalised((np.asarray(u) - cam.u0) / cam.fu, (np.asarray(n) - cam.n0)
                                / cam.fn, d)  # fmt: skip
    return cam.fu * x + cam.u0, cam.fn * y + cam.n0


@lru_cache(maxsize=4)
def ideal_map(cam: CameraIntrinsics, d: LensDistortion):
    """``(u, n)``, float64 arrays of shape (height, width): the ideal pinhole coordinates of
    every raw pixel centre ``(i + 0.5, j + 0.5)`` (what the renderer traces through a lens)."""
    u = np.arange(int(cam.width), dtype=float) + 0.5
    n = np.arange(int(cam.height), dtype=float) + 0.5
    uu, nn = np.meshgrid(u, n)
    iu, inn = undistort_pixels(uu, nn, cam, d)
    iu, inn = np.ascontiguousarray(iu), np.ascontiguousarray(inn)
    iu.setflags(write=False)
    inn.setflags(write=False)
    return iu, inn
