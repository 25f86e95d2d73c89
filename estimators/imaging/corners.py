"""Sub-pixel corners of a quadrilateral region (numpy only): a first quadrilateral from the
extreme boundary points, then gradient-weighted line fits of its sides and their
intersections.

Step 4 of :func:`estimators.imaging.detector.detect` (docs/rendering.md "Detector"); coordinates are
continuous ``(u, n)`` with pixel centres at ``+0.5``.
"""

from __future__ import annotations

import math

import numpy as np


def initial_quad(points: np.ndarray, centre: np.ndarray):
    """Four corners (4, 2) from boundary points, or None: the farthest point from the centre,
    the farthest from it, and the farthest on each side of their diagonal."""
    p1 = points[np.argmax(np.sum((points - centre) ** 2, axis=1))]
    p3 = points[np.argmax(np.sum((points - p1) ** 2, axis=1))]
    diag = p3 - p1
    length = math.hypot(*diag)
    if length < 2.0:
        return None
    side = ((points[:, 0] - p1[0]) * diag[1] - (points[:, 1] - p1[1]) * diag[0]) / length
    p2 = points[np.argmax(side)]
    p4 = points[np.argmin(side)]
    if side.max() < 1.0 or side.min() > -1.0:
        return None
    return np.array([p1, p2, p3, p4])


def _fit_line(along, dist, w, a, t, normal):
    """Weighted least-squares line ``dist = c + slope * along`` in the frame of the current
    side (origin ``a``, direction ``t``, normal ``normal``): (point, unit direction) or None.
    A regression on the along-side coordinate, not a free TLS direction: short sides (a few
    pixels long and a band as wide) keep their orientation."""
    total = w.sum()
    if not total > 0 or len(along) < 3:
        return None
    sm = (w * along).sum() / total
    dm = (w * dist).sum() / total
    var = (w * (along - sm) ** 2).sum() / total
    if not var > 1e-6:
        return None
    slope = (w * (along - sm) * (dist - dm)).sum() / total / var
    point = a + sm * t + dm * normal
    direction = t + slope * normal
    return point, direction / math.hypot(*direction)


def _intersect(l1, l2):
    (p, d), (q, e) = l1, l2
    den = d[0] * e[1] - d[1] * e[0]
    if abs(den) < 1e-9:
        return None
    t = ((q[0] - p[0]) * e[1] - (q[1] - p[1]) * e[0]) / den
    return p + t * d


def refine_corners(sub: np.ndarray, quad: np.ndarray, dark: bool, band: float):
    """Sub-pixel corners (4, 2) in sub-image coordinates (u, n), or None.

    Central-difference gradients of ``sub`` at interior pixel centres (those above 10 % of the
    largest magnitude); per side, pixels within
    ``band`` of the current side line and away from its ends, weights ``max(0, +-g . n_out)``,
    a weighted TLS line; two passes (the second band 0.75x around the first lines).
    """
    gu = np.zeros_like(sub)
    gn = np.zeros_like(sub)
    gu[:, 1:-1] = 0.5 * (sub[:, 2:] - sub[:, :-2])
    gn[1:-1, :] = 0.5 * (sub[2:, :] - sub[:-2, :])
    if not dark:
        gu, gn = -gu, -gn
    # only pixels with a gradient above 10 % of the largest can weigh in a fit
    mag = np.abs(gu) + np.abs(gn)
    rows, cols = np.nonzero(mag > 0.1 * mag.max())
    uu, nn = cols + 0.5, rows + 0.5
    gu, gn = gu[rows, cols], gn[rows, cols]
    corners = quad.astype(float)
    for sweep, bw in enumerate((band, 0.75 * band)):
        centre = corners.mean(axis=0)
        lines = []
        for k in range(4):
            a, b = corners[k], corners[(k + 1) % 4]
            t = b - a
            length = math.hypot(*t)
            if length < 2.0:
                return None
            t = t / length
            normal = np.array([t[1], -t[0]])
            if np.dot(normal, a - centre) < 0:
                normal = -normal
            du, dn = uu - a[0], nn - a[1]
            dist = du * normal[0] + dn * normal[1]
            along = du * t[0] + dn * t[1]
            trim = min(1.5, 0.2 * length) if sweep == 0 else min(1.0, 0.15 * length)
            sel = (np.abs(dist) <= bw) & (along >= trim) & (along <= length - trim)
            w = gu[sel] * normal[0] + gn[sel] * normal[1]
            keep = w > 0
            line = _fit_line(along[sel][keep], dist[sel][keep], w[keep], a, t, normal)
            if line is None:
                return None
            lines.append(line)
        new = [_intersect(lines[k - 1], lines[k]) for k in range(4)]
        if any(c is None for c in new):
            return None
        corners = np.array(new)
    return corners
