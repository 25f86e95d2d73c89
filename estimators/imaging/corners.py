"""Sub-pixel corners of a quadrilateral region (numpy only): a first quadrilateral from the
extreme boundary points, then gradient-weighted line fits of its sides, in bands that follow
the blur each side shows, and their intersections.

Step 4 of :func:`estimators.imaging.detector.detect` (docs/rendering.md "Detector"); coordinates are
continuous ``(u, n)`` with pixel centres at ``+0.5``. The four sides are fitted at once, as
arrays of (pixels x sides), so that a fit costs a fixed few dozen numpy calls whatever the
target's size.
"""

from __future__ import annotations

import math

import numpy as np

#: Index of the next and of the previous vertex of a quadrilateral (cyclic).
NEXT = np.array([1, 2, 3, 0])
PREV = np.array([3, 0, 1, 2])


def initial_quad(points: np.ndarray, centre):
    """Four corners (4, 2) from boundary points, or None: the farthest point from the centre,
    the farthest from it, and the farthest on each side of their diagonal."""
    p1 = points[np.argmax(np.sum((points - centre) ** 2, axis=1))]
    p3 = points[np.argmax(np.sum((points - p1) ** 2, axis=1))]
    diag = p3 - p1
    length = math.hypot(*diag)
    if length < 2.0:
        return None
    side = ((points[:, 0] - p1[0]) * diag[1] - (points[:, 1] - p1[1]) * diag[0]) / length
    k2, k4 = int(np.argmax(side)), int(np.argmin(side))
    if side[k2] < 1.0 or side[k4] > -1.0:
        return None
    return np.array([p1, points[k2], p3, points[k4]])


#: Passes of the side fits; the first band's half width [px] (a sharp edge's gradient profile
#: is about 1.5 px wide each side) and the band in units of the measured spread.
PASSES = 3
FIRST_BAND = 2.5
BAND_SPREADS = 3.0
#: Largest band [px]: a motion blur of ~20 px across a side (a spread of ~6 px).
REACH = 12.0
#: Shortest side [px] of a quadrilateral the fit works on (a target of 4 px seen at 45 deg
#: has a first quadrilateral with sides of about 1.5 px).
MIN_SIDE = 1.2


def _as_list(points):
    """Points as a list of pairs (a numpy array's ``tolist``, one call instead of one per
    element)."""
    return points.tolist() if isinstance(points, np.ndarray) else list(points)


def _frames(corners):
    """Per side k -> k+1 of a convex quadrilateral (a (4, 2) array or a list of four (u, n)):
    unit direction ``t``, length and outward normal, as lists of Python floats (four sides
    are cheaper in plain arithmetic than in numpy calls)."""
    pts = [(float(u), float(n)) for u, n in _as_list(corners)]
    cu = sum(p[0] for p in pts) / 4.0
    cn = sum(p[1] for p in pts) / 4.0
    t, length, normal = [], [], []
    for k in range(4):
        (u0, n0), (u1, n1) = pts[k], pts[(k + 1) % 4]
        du, dn = u1 - u0, n1 - n0
        d = math.hypot(du, dn)
        tu, tn = (du / d, dn / d) if d > 0.0 else (1.0, 0.0)
        nu, nn = tn, -tu
        if nu * (u0 - cu) + nn * (n0 - cn) < 0.0:  # outward: away from the centroid
            nu, nn = -nu, -nn
        t.append((tu, tn))
        length.append(d)
        normal.append((nu, nn))
    return t, length, normal


def gradient_pixels(sub: np.ndarray, quad: np.ndarray, dark: bool):
    """Pixel centres (P, 2) and gradients (P, 2) of ``sub`` near the sides of ``quad``:
    central differences at interior pixels whose magnitude is above 10 % of the largest,
    within reach of a band (:data:`REACH`, at most 0.45 of the longest side) of a side; None
    when a side is under MIN_SIDE."""
    gu = np.zeros_like(sub)
    gn = np.zeros_like(sub)
    np.subtract(sub[:, 2:], sub[:, :-2], out=gu[:, 1:-1])
    np.subtract(sub[2:, :], sub[:-2, :], out=gn[1:-1, :])
    mag = np.abs(gu) + np.abs(gn)
    rows, cols = np.nonzero(mag > 0.1 * mag.max())
    t, length, normal = _frames(quad)
    if min(length) < MIN_SIDE:
        return None
    reach = min(REACH, 0.45 * max(length)) + 1.0
    xy = np.column_stack([cols + 0.5, rows + 0.5])
    # (P, 8): distances to the four sides' lines, then positions along them
    axes = np.array(normal + t).T
    proj = xy @ axes - np.einsum("ij,ij->i", np.vstack([quad, quad]), axes.T)
    near = np.any((np.abs(proj[:, :4]) <= reach) & (proj[:, 4:] >= -reach)
                  & (proj[:, 4:] <= np.array(length) + reach), axis=1)  # fmt: skip
    rows, cols = rows[near], cols[near]
    sign = 0.5 if dark else -0.5  # central differences; the gradient toward the ground
    return xy[near], sign * np.column_stack([gu[rows, cols], gn[rows, cols]])


def refine_corners(sub: np.ndarray, quad: np.ndarray, dark: bool, to_ideal=None,
                   first_band: float = FIRST_BAND):
    """Sub-pixel corners (4, 2) in sub-image coordinates (u, n) and the sides' spreads (4,)
    [px] (the measured blur across each side), or None.

    Central-difference gradients of ``sub`` at interior pixel centres (those above 10 % of the
    largest magnitude); per side, pixels within the side's band of its current line and away
    from its ends, weights ``max(0, +-g . n_out)`` (the gradient along the outward normal: the
    first moment of a symmetric edge profile is the edge, for a sharp, blurred or
    motion-blurred edge alike), and a weighted least-squares line ``dist = c + slope along``
    in the side's frame (a regression on the along-side coordinate, not a free TLS direction:
    short sides, a few pixels long and a band as wide, keep their orientation). The band starts
    at ``first_band`` px (FIRST_BAND; wider from a rougher start) and then follows each
    side's spread ``sigma`` (the weighted standard deviation of the distances about its line:
    the width of the edge's gradient profile): ``1 + 3 sigma`` (a Gaussian blur of ``b`` px
    gives ``sigma ~ b``, a motion of ``M`` px across the side ``sigma ~ M / sqrt(12)``), at
    most 0.45 of the side and REACH.
    ``to_ideal(u, n)`` maps pixel centres to ideal pinhole coordinates (a lens's
    undistortion): the lines are fitted there, where the sides are straight, and ``quad`` and
    the result are ideal coordinates.
    """
    found = gradient_pixels(sub, quad, dark)
    if found is None:
        return None
    xy, g = found
    if to_ideal is not None:
        xy = np.column_stack(to_ideal(xy[:, 0], xy[:, 1]))
    xy_t, g_t = np.ascontiguousarray(xy.T), np.ascontiguousarray(g.T)  # (2, P): rows per side
    corners = [(float(u), float(n)) for u, n in _as_list(quad)]
    bands = [float(first_band)] * 4
    spreads = [0.0] * 4
    moments = np.empty((6, 4, xy.shape[0]))
    for sweep in range(PASSES):
        t, length, normal = _frames(corners)
        if min(length) < MIN_SIDE:
            return None
        offsets = [normal[k][0] * corners[k][0] + normal[k][1] * corners[k][1] for k in range(4)]
        offsets += [t[k][0] * corners[k][0] + t[k][1] * corners[k][1] for k in range(4)]
        proj = np.array(normal + t) @ xy_t - np.array(offsets)[:, None]  # (8, P)
        dist, along = proj[:4], proj[4:]
        trim = [min(1.5, 0.2 * v) if sweep == 0 else min(1.0, 0.15 * v) for v in length]
        half = [0.5 * v for v in length]
        limits = np.array([bands, half, [h - m for h, m in zip(half, trim)]])[:, :, None]
        w = np.array(normal) @ g_t  # the gradient along each side's outward normal
        sel = (np.abs(dist) <= limits[0]) & (np.abs(along - limits[1]) <= limits[2]) & (w > 0)
        # the weighted moments of each side: 1, a, d, a a, a d, d d
        w0, wa, wd = moments[0], moments[1], moments[2]
        np.multiply(w, sel, out=w0)
        np.multiply(w0, along, out=wa)
        np.multiply(w0, dist, out=wd)
        np.multiply(wa, along, out=moments[3])
        np.multiply(wa, dist, out=moments[4])
        np.multiply(wd, dist, out=moments[5])
        m = moments.sum(axis=2).tolist()
        count = sel.sum(axis=1).tolist()
        lines = []
        for k in range(4):
            s0 = m[0][k]
            if not s0 > 0.0 or count[k] < 3:
                return None
            sm, dm = m[1][k] / s0, m[2][k] / s0
            var = m[3][k] / s0 - sm * sm
            if not var > 1e-6:
                return None
            cov = m[4][k] / s0 - sm * dm
            slope = cov / var
            spreads[k] = math.sqrt(max(m[5][k] / s0 - dm * dm - slope * cov, 0.0))
            bands[k] = min(max(1.5, 1.0 + BAND_SPREADS * spreads[k]),
                           max(1.5, min(REACH, 0.45 * length[k])))  # fmt: skip
            (tu, tn), (nu, nn) = t[k], normal[k]
            point = (corners[k][0] + sm * tu + dm * nu, corners[k][1] + sm * tn + dm * nn)
            lines.append((point, (tu + slope * nu, tn + slope * nn)))
        new = []
        for k in range(4):  # corner k: the lines of sides k-1 and k
            (p, d), (q, e) = lines[k - 1], lines[k]
            den = d[0] * e[1] - d[1] * e[0]
            if abs(den) < 1e-9:
                return None
            s = ((q[0] - p[0]) * e[1] - (q[1] - p[1]) * e[0]) / den
            new.append((p[0] + s * d[0], p[1] + s * d[1]))
        corners = new
    return np.array(corners), np.array(spreads)
