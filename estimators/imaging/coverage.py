"""Anti-aliased area coverage of ground shapes in the image (numpy only): convex polygons
(target, rectangles, code cells, the shadow's half-plane) and ellipses (docs/rendering.md
"Target and decoys").

A ground line ``l . (x, y, 1) = 0`` (positive inside) maps to the image line ``l_i = H^-T l``
(``H`` the plane-to-image homography of :func:`estimators.imaging.projection.plane_homography`),
and since ``l_i . (u, n, 1) = (l . g) / Z`` the sign is kept for every point in front of the
camera; ``d = l_i . (u, n, 1) / |l_i[:2]|`` is the signed distance in pixels to the edge's image
(lines map to lines). A polygon's coverage is ``prod_k clip(0.5 + d_k, 0, 1)``: a one-pixel
ramp, the exact area of a pixel cut by one straight edge parallel to an axis and symmetric
about the edge in general, so edge positions are unbiased. An ellipse's image is a conic
``Q(p) = p^T C p``, ``C = H^-T C_g H^-1``; its signed distance is ``-Q / |grad Q|`` to first
order.

Pixel coordinates: ``coords = (u, n)`` of the pixels of a box (broadcastable arrays): the
pixel centres ``(i + 0.5, j + 0.5)`` of an ideal pinhole, or, through a lens, their ideal
coordinates (``estimators.imaging.lens.ideal_map``), where straight ground lines are straight.
"""

from __future__ import annotations

import math

import numpy as np


def polygon_lines(vertices_xy) -> np.ndarray:
    """Ground lines (k, 3) of a convex polygon's edges, positive inside: ``l . (x, y, 1)``."""
    v = np.asarray(vertices_xy, dtype=float)
    w = v[np.r_[1 : len(v), 0]]  # the next vertex
    orient = 1.0 if np.sum(v[:, 0] * w[:, 1] - w[:, 0] * v[:, 1]) > 0 else -1.0
    nx, ny = -(w[:, 1] - v[:, 1]) * orient, (w[:, 0] - v[:, 0]) * orient  # inward normals
    return np.column_stack([nx, ny, -(nx * v[:, 0] + ny * v[:, 1])])


def bbox(H, points_xy, margin: float, height: int, width: int, lens_margin: float = 0.0):
    """Pixel bounding box (r0, r1, c0, c1) of ground points' images, or the whole image when
    one is not in front of the camera; None when it is empty. ``lens_margin`` [px] widens it
    by the largest displacement of the lens distortion."""
    p = np.asarray(points_xy) @ H[:, :2].T + H[:, 2]
    if np.all(p[:, 2] > 0.0):
        u, n = p[:, 0] / p[:, 2], p[:, 1] / p[:, 2]
        m = margin + lens_margin
        c0 = max(int(math.floor(u.min() - m)), 0)
        c1 = min(int(math.ceil(u.max() + m)), width)
        r0 = max(int(math.floor(n.min() - m)), 0)
        r1 = min(int(math.ceil(n.max() + m)), height)
    else:
        r0, r1, c0, c1 = 0, height, 0, width
    if r1 <= r0 or c1 <= c0:
        return None
    return r0, r1, c0, c1


def clip_box(box, window):
    """The intersection of two pixel boxes ``(r0, r1, c0, c1)``, or None when it is empty
    (or ``box`` is None)."""
    if box is None:
        return None
    r0, r1 = max(int(box[0]), window[0]), min(int(box[1]), window[1])
    c0, c1 = max(int(box[2]), window[2]), min(int(box[3]), window[3])
    return (r0, r1, c0, c1) if r1 > r0 and c1 > c0 else None


def box_coords(box, lens_map=None):
    """``(u, n)`` of the pixels of ``box``: a row and a column of pixel centres, or the
    slices of a lens's ideal-coordinate map (full arrays)."""
    r0, r1, c0, c1 = box
    if lens_map is None:
        u = np.arange(c0, c1, dtype=float) + 0.5
        n = (np.arange(r0, r1, dtype=float) + 0.5)[:, None]
        return u, n
    return lens_map[0][r0:r1, c0:c1], lens_map[1][r0:r1, c0:c1]


def polygon_coverage(Hinv, lines, coords) -> np.ndarray:
    """Area coverage of a convex ground polygon at the pixels ``coords``.

    Image lines ``l_i = H^-T l`` (sign kept for points in front), signed distance
    ``d = l_i . (u, n, 1) / |l_i[:2]|`` at the pixels, coverage ``prod clip(0.5 + d)``.
    """
    u, n = coords
    image_lines = lines @ Hinv  # rows: (H^-T l)^T = l^T H^-1
    image_lines /= np.hypot(image_lines[:, 0], image_lines[:, 1])[:, None]
    cov = None
    for a, b, c in image_lines:
        ramp = np.clip((a * u + 0.5) + (b * n + c), 0.0, 1.0)
        cov = ramp if cov is None else np.multiply(cov, ramp, out=cov)
    return cov


def ellipse_coverage(Hinv, centre, half_x: float, half_y: float, psi: float, coords):
    """Area coverage of a ground ellipse (half axes ``half_x`` along ``psi``, ``half_y``
    across; a disc when equal): ``Q = p^T C p`` with ``C = H^-T C_g H^-1`` (the conic image),
    signed distance ``-Q / |grad Q|`` (first order), ramp ``clip(0.5 + d)``."""
    cx, cy = centre
    c, s = math.cos(psi), math.sin(psi)
    # C_g: ((x - c) . a)^2 / hx^2 + ((x - c) . b)^2 / hy^2 - 1, a = (c, s), b = (-s, c)
    M = np.array([[c, s], [-s, c]])
    D = np.diag([1.0 / half_x**2, 1.0 / half_y**2])
    A = M.T @ D @ M
    t = -A @ np.array([cx, cy])
    Cg = np.array(
        [[A[0, 0], A[0, 1], t[0]], [A[1, 0], A[1, 1], t[1]],
         [t[0], t[1], float(np.array([cx, cy]) @ A @ np.array([cx, cy])) - 1.0]]
    )  # fmt: skip
    C = Hinv.T @ Cg @ Hinv
    u, n = coords
    gu = C[0, 0] * u + C[0, 1] * n + C[0, 2]
    gn = C[1, 0] * u + C[1, 1] * n + C[1, 2]
    q = gu * u + gn * n + (C[2, 0] * u + C[2, 1] * n + C[2, 2])
    with np.errstate(all="ignore"):
        d = -q / (2.0 * np.hypot(gu, gn))
    return np.clip(0.5 + np.nan_to_num(d, nan=-1.0), 0.0, 1.0)
