"""Sub-pixel sides of a sharp quadrilateral on rough ground (numpy only): each side's line
refitted to the coverage its pixels show, with a ground level of its own measured along it.

The gradient-weighted line fits of :mod:`estimators.imaging.corners` take the first moment
of each side's gradient profile. On textured ground that profile is not symmetric: the
target's grey is uniform, the ground beside it is not, and the ground's own gradients within
the band (a dark patch of texture touching one side) pull that side's line outward or inward
by up to a pixel. Here the ground is measured instead of assumed:

* side ``k``'s pixels within a band of its line (``d`` the signed distance, positive outside
  the quadrilateral, ``a`` the position along the side), away from its ends;
* the ground beside the side: in bins of BIN_PX along it, a line ``G(d) = g0 + g1 d`` fitted
  to the pixels wholly outside (``d > GROUND_FROM``) and extrapolated to the edge's pixels
  (a texture smooth at the scale of a pixel or two, rough at the target's);
* the target's grey ``T``: the median of the side's pixels wholly inside (``d < -1``);
* each pixel's coverage by the target ``c = (G(d) - I) / (G(d) - T)`` (the pixel's grey is
  the area-weighted mean of the two);
* the line ``d = e + s a`` fitted by Gauss-Newton to ``c = F(e + s a - d)``, ``F`` the
  coverage of a unit pixel by a half-plane at the side's angle: the step convolved with two
  boxes of widths ``|cos|`` and ``|sin|`` of the side's normal (a quadratic spline,
  estimators.imaging.model_fit's profile with the pixel's footprint for the blur).

Only for sides the line fit measured sharp (spread at most SHARP_SPREAD): a blurred side's
profile is the blur's, which the line fit's moments already follow.
"""

from __future__ import annotations

import math

import numpy as np

from .corners import _frames

#: Largest spread of a side's gradient profile [px] (estimators.imaging.corners) for which
#: its line is refitted (a sharp edge: 0.5 to 0.8 px; a motion or optical blur widens it).
SHARP_SPREAD = 1.1
#: The band [px]: inside to -BAND_IN, outside to +BAND_OUT; the ground's pixels are those
#: beyond GROUND_FROM (a pixel's footprint, sqrt(2) / 2 at 45 deg, is then wholly outside).
BAND_IN, BAND_OUT, GROUND_FROM = 2.0, 3.6, 0.9
#: Length of the bins along a side in which the ground is measured [px].
BIN_PX = 3.0
#: Gauss-Newton iterations on each side's line; largest step of its offset [px].
ITERATIONS = 4
MAX_STEP = 0.5


def pixel_coverage(s: np.ndarray, nu: float, nn: float):
    """Coverage (P,) of unit pixels whose centres are ``s`` px inside a half-plane with unit
    normal ``(nu, nn)``, and its derivative by ``s``: the step convolved with boxes of widths
    ``v = |nu|`` and ``w = |nn|``, ``F(s) = (R(s + A) - R(s + B) - R(s - B) + R(s - A)) /
    (2 v w)``, ``R(x) = max(x, 0)^2``, ``A = (v + w) / 2``, ``B = |v - w| / 2`` (widths under
    0.02 are taken as 0.02: a side along a pixel row is then a ramp over one pixel, to within
    a thousandth)."""
    v, w = max(abs(nu), 0.02), max(abs(nn), 0.02)
    A, B, k = 0.5 * (v + w), 0.5 * abs(v - w), 0.5 / (v * w)
    pa, pb = np.maximum(s + A, 0.0), np.maximum(s + B, 0.0)
    ma, mb = np.maximum(s - A, 0.0), np.maximum(s - B, 0.0)
    return (pa * pa - pb * pb - mb * mb + ma * ma) * k, 2.0 * (pa - pb - mb + ma) * k


def _ground(a, d, grey, length):
    """The ground's grey extrapolated to every pixel (P,): per bin along the side, a line in
    ``d`` fitted to the pixels beyond GROUND_FROM (at least 3 of them at two distances), else
    the median of the ground pixels of the whole side; None without ground pixels."""
    out = d > GROUND_FROM
    if np.count_nonzero(out) < 4:
        return None
    level = np.full(a.shape, float(np.median(grey[out])))
    bins = max(1, int(round(length / BIN_PX)))
    index = np.clip((a / max(length, 1e-9) * bins).astype(int), 0, bins - 1)
    for b in range(bins):
        here = index == b
        sel = here & out
        if np.count_nonzero(sel) < 3:
            continue
        x, y = d[sel], grey[sel]
        xm, ym = float(x.mean()), float(y.mean())
        var = float(((x - xm) ** 2).sum())
        slope = float(((x - xm) * (y - ym)).sum()) / var if var > 0.25 else 0.0
        level[here] = ym + slope * (d[here] - xm)
    return level


def level_edges(sub: np.ndarray, corners: np.ndarray, spreads: np.ndarray, to_ideal=None):
    """``corners`` (4, 2) with each sharp side's line refitted (see the module), in the
    coordinates of ``corners`` (sub-image pixels, or ideal ones through ``to_ideal``); the
    corners unchanged when a side's fit is not possible."""
    h, w = sub.shape
    t, length, normal = _frames(corners)
    pts = np.asarray(corners, dtype=float)
    lo = np.floor(pts.min(axis=0) - BAND_OUT - 1).astype(int)
    hi = np.ceil(pts.max(axis=0) + BAND_OUT + 1).astype(int)
    c0, r0 = max(lo[0], 0), max(lo[1], 0)
    c1, r1 = min(hi[0], w), min(hi[1], h)
    cols, rows = np.meshgrid(np.arange(c0, c1), np.arange(r0, r1))
    u, n = cols.ravel() + 0.5, rows.ravel() + 0.5
    if to_ideal is not None:
        u, n = to_ideal(u, n)
    grey_all = sub[r0:r1, c0:c1].ravel().astype(float)
    lines = []
    for k in range(4):
        (tu, tn), (nu, nn), L = t[k], normal[k], length[k]
        pu, pn = pts[k]
        d = (u - pu) * nu + (n - pn) * nn
        a = (u - pu) * tu + (n - pn) * tn
        trim = min(1.5, 0.2 * L)
        sel = (d >= -BAND_IN) & (d <= BAND_OUT) & (a >= trim) & (a <= L - trim)
        line = None
        if spreads[k] <= SHARP_SPREAD and np.count_nonzero(sel) >= 12:
            line = _side_line(a[sel], d[sel], grey_all[sel], L, nu, nn)
        if line is None:
            line = (0.0, 0.0)
        e, s = line
        # the line d = e + s a in the side's frame, as a point and a direction
        lines.append(((pu + e * nu, pn + e * nn), (tu + s * nu, tn + s * nn)))
    new = []
    for k in range(4):
        (p, dk), (q, ek) = lines[k - 1], lines[k]
        den = dk[0] * ek[1] - dk[1] * ek[0]
        if abs(den) < 1e-9:
            return np.asarray(corners, dtype=float)
        sk = ((q[0] - p[0]) * ek[1] - (q[1] - p[1]) * ek[0]) / den
        new.append((p[0] + sk * dk[0], p[1] + sk * dk[1]))
    return np.array(new)


def _side_line(a, d, grey, length, nu, nn):
    """``(e, s)`` of the side's line ``d = e + s a`` fitted to its pixels' coverages, or None
    (no ground or target measured, no contrast, a fit that does not converge)."""
    inside = d < -1.0
    if np.count_nonzero(inside) < 3:
        return None
    target = float(np.median(grey[inside]))
    ground = _ground(a, d, grey, length)
    if ground is None:
        return None
    contrast = ground - target
    if not float(np.median(contrast)) > 4.0:
        return None
    cover = np.clip((ground - grey) / np.maximum(contrast, 1.0), -0.5, 1.5)
    e = s = 0.0
    am = 0.5 * length
    for _ in range(ITERATIONS):
        model, slope = pixel_coverage(e + s * (a - am) - d, nu, nn)
        r = cover - model
        ja, jb = slope, slope * (a - am)
        m00, m01, m11 = float(ja @ ja), float(ja @ jb), float(jb @ jb)
        det = m00 * m11 - m01 * m01
        if not det > 1e-9 * max(m00 * m11, 1e-12):
            return None
        g0, g1 = float(ja @ r), float(jb @ r)
        de = (m11 * g0 - m01 * g1) / det
        ds = (m00 * g1 - m01 * g0) / det
        de = max(-MAX_STEP, min(MAX_STEP, de))
        e, s = e + de, s + ds
        if abs(de) < 1e-3:
            break
    if not (math.isfinite(e) and abs(e) < 1.5 and abs(s) < 0.2):
        return None
    return e - s * am, s
