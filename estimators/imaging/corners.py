"""Sub-pixel corners of a quadrilateral region (numpy only): a first quadrilateral from the
extreme boundary points, then gradient-weighted line fits of its sides, in bands that follow
the blur each side shows, and their intersections.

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


def _intersect(l1, l2):
    (p, d), (q, e) = l1, l2
    den = d[0] * e[1] - d[1] * e[0]
    if abs(den) < 1e-9:
        return None
    t = ((q[0] - p[0]) * e[1] - (q[1] - p[1]) * e[0]) / den
    return p + t * d


#: Passes of the side fits; the first band's half width [px] (a sharp edge's gradient profile
#: is about 1.5 px wide each side) and the band in units of the measured spread.
PASSES = 3
FIRST_BAND = 2.5
BAND_SPREADS = 3.0
#: Largest band [px]: a motion blur of ~20 px across a side (a spread of ~6 px).
REACH = 12.0


def refine_corners(sub: np.ndarray, quad: np.ndarray, dark: bool, to_ideal=None):
    """Sub-pixel corners (4, 2) in sub-image coordinates (u, n) and the sides' spreads (4,)
    [px] (the measured blur across each side), or None.

    Central-difference gradients of ``sub`` at interior pixel centres (those above 10 % of the
    largest magnitude); per side, pixels within the side's band of its current line and away
    from its ends, weights ``max(0, +-g . n_out)`` (the gradient along the outward normal: the
    first moment of a symmetric edge profile is the edge, for a sharp, blurred or
    motion-blurred edge alike), and a weighted least-squares line ``dist = c + slope along``
    in the side's frame (a regression on the along-side coordinate, not a free TLS direction:
    short sides, a few pixels long and a band as wide, keep their orientation). The four
    sides are fitted at once (arrays of pixels x sides). The band starts at FIRST_BAND px and
    then follows each side's spread ``sigma`` (the weighted standard deviation of the
    distances about its line: the width of the edge's gradient profile): ``1 + 3 sigma`` (a
    Gaussian blur of ``b`` px gives ``sigma ~ b``, a motion of ``M`` px across the side
    ``sigma ~ M / sqrt(12)``), at most 0.45 of the side and REACH. ``to_ideal(u, n)`` maps pixel
    centres to ideal pinhole coordinates (a lens's undistortion): the lines are fitted there,
    where the sides are straight, and ``quad`` and the result are ideal coordinates.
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
    # only pixels within reach of a band (REACH) of the first quadrilateral's sides
    a, t = quad, np.roll(quad, -1, axis=0) - quad
    length = np.hypot(t[:, 0], t[:, 1])
    if not np.all(length >= 2.0):
        return None
    t = t / length[:, None]
    reach = min(REACH, 0.45 * float(length.max())) + 1.0
    du, dn = uu[:, None] - a[:, 0], nn[:, None] - a[:, 1]
    dist = np.abs(du * t[:, 1] - dn * t[:, 0])
    along = du * t[:, 0] + dn * t[:, 1]
    near = np.any((dist <= reach) & (along >= -reach) & (along <= length + reach), axis=1)
    rows, cols, uu, nn = rows[near], cols[near], uu[near], nn[near]
    if to_ideal is not None:
        uu, nn = to_ideal(uu, nn)
    gu, gn = gu[rows, cols][:, None], gn[rows, cols][:, None]
    uu, nn = uu[:, None], nn[:, None]
    corners = quad.astype(float)
    bands = np.full(4, FIRST_BAND)
    spreads = np.zeros(4)
    for sweep in range(PASSES):
        a = corners
        t = np.roll(corners, -1, axis=0) - a
        length = np.hypot(t[:, 0], t[:, 1])
        if not np.all(length >= 2.0):
            return None
        t = t / length[:, None]
        normal = np.column_stack([t[:, 1], -t[:, 0]])
        outward = np.sum(normal * (a - corners.mean(axis=0)), axis=1) < 0
        normal[outward] *= -1.0
        du, dn = uu - a[:, 0], nn - a[:, 1]  # (pixels, sides)
        dist = du * normal[:, 0] + dn * normal[:, 1]
        along = du * t[:, 0] + dn * t[:, 1]
        trim = np.minimum(1.5, 0.2 * length) if sweep == 0 else np.minimum(1.0, 0.15 * length)
        w = gu * normal[:, 0] + gn * normal[:, 1]
        sel = (np.abs(dist) <= bands) & (along >= trim) & (along <= length - trim) & (w > 0)
        w = np.where(sel, w, 0.0)
        total = w.sum(axis=0)
        if not np.all(total > 0) or np.any(sel.sum(axis=0) < 3):
            return None
        sm = (w * along).sum(axis=0) / total
        dm = (w * dist).sum(axis=0) / total
        da, dd = along - sm, dist - dm
        var = (w * da * da).sum(axis=0) / total
        if not np.all(var > 1e-6):
            return None
        slope = (w * da * dd).sum(axis=0) / total / var
        off = dd - slope * da
        spreads = np.sqrt(np.maximum((w * off * off).sum(axis=0) / total, 0.0))
        bands = np.minimum(np.maximum(1.5, 1.0 + BAND_SPREADS * spreads),
                           np.maximum(1.5, np.minimum(REACH, 0.45 * length)))  # fmt: skip
        point = a + sm[:, None] * t + dm[:, None] * normal
        direction = t + slope[:, None] * normal
        lines = [(point[k], direction[k]) for k in range(4)]
        new = [_intersect(lines[k - 1], lines[k]) for k in range(4)]
        if any(c is None for c in new):
            return None
        corners = np.array(new)
    return corners, spreads
