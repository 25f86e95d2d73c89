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
* the target's grey ``T``: the mean of the side's pixels wholly inside (``d < -1``);
* each pixel's coverage by the target ``c = (G(d) - I) / (G(d) - T)`` (the pixel's grey is
  the area-weighted mean of the two);
* the line ``d = e + s a`` fitted by Gauss-Newton to ``c = F(e + s a - d)``, ``F`` the
  coverage of a unit pixel by a half-plane at the side's angle: the step convolved with two
  boxes of widths ``|cos|`` and ``|sin|`` of the side's normal (a quadratic spline,
  estimators.imaging.model_fit's profile with the pixel's footprint for the blur).

Only for sides the line fit measured sharp (spread at most REFIT_SPREAD, or REFIT_ROUGH_SPREAD
when the opposite side is sharp: the texture widens one side's gradient profile, a blur
opposite sides alike): a blurred side's profile is the blur's, which the line fit's moments
already follow.
"""

from __future__ import annotations

import numpy as np

from .corners import _frames

#: Largest spread of a side's gradient profile [px] (estimators.imaging.corners) for which
#: its line is refitted (a sharp edge: 0.5 to 0.8 px; a motion or optical blur widens it).
REFIT_SPREAD = 1.1
#: A side up to REFIT_ROUGH_SPREAD [px] is refitted too when the opposite side is sharp: a blur
#: spreads opposite sides alike (the optics all four, a motion the two across it), the
#: ground's texture one side at a time.
REFIT_ROUGH_SPREAD = 1.6
#: The band [px]: inside to -BAND_IN, outside to +BAND_OUT; the ground's pixels are those
#: beyond GROUND_FROM (a pixel's footprint, sqrt(2) / 2 at 45 deg, is then wholly outside).
BAND_IN, BAND_OUT, GROUND_FROM = 2.0, 3.6, 0.9
#: Length of the bins along a side in which the ground is measured [px].
BIN_PX = 3.0
#: Share of a side's mean contrast below which a pixel's contrast leaves it out of the
#: side's fit (above it, it weighs as the share squared: the coverage's certainty).
LOW_CONTRAST = 0.4
#: Gauss-Newton iterations on each side's line; largest step of its offset [px].
ITERATIONS = 3
MAX_STEP = 0.5


def pixel_coverage(s: np.ndarray, nu, nn):
    """Coverage of unit pixels whose centres are ``s`` px inside a half-plane with unit
    normal ``(nu, nn)`` (floats, or arrays that broadcast with ``s``), and its derivative by
    ``s``: the step convolved with boxes of widths ``v = |nu|`` and ``w = |nn|``,
    ``F(s) = (R(s + A) - R(s + B) - R(s - B) + R(s - A)) / (2 v w)``, ``R(x) = max(x, 0)^2``,
    ``A = (v + w) / 2``, ``B = |v - w| / 2`` (widths under 0.02 are taken as 0.02: a side
    along a pixel row is then a ramp over one pixel, to within a thousandth)."""
    v, w = np.maximum(np.abs(nu), 0.02), np.maximum(np.abs(nn), 0.02)
    A, B, k = 0.5 * (v + w), 0.5 * np.abs(v - w), 0.5 / (v * w)
    pa, pb = np.maximum(s + A, 0.0), np.maximum(s + B, 0.0)
    ma, mb = np.maximum(s - A, 0.0), np.maximum(s - B, 0.0)
    return (pa * pa - pb * pb - mb * mb + ma * ma) * k, 2.0 * (pa - pb - mb + ma) * k


def _ground(side, a, d, grey, lengths):
    """The ground's grey extrapolated to each pixel (P,) of the sides ``side`` (P,), and the
    sides (4,) that have at least 4 ground pixels (those beyond GROUND_FROM): per bin of
    BIN_PX along a side, the line in ``d`` of least squares through its ground pixels (flat
    where they span under half a pixel of ``d``; a bin with fewer than 3 of them takes the
    mean of the side's)."""
    out = d > GROUND_FROM
    count = np.bincount(side[out], minlength=4)
    bins = np.maximum(1, np.rint(np.asarray(lengths) / BIN_PX).astype(np.intp))
    scale = bins / np.maximum(lengths, 1e-9)
    first = np.concatenate([[0], np.cumsum(bins)[:-1]])  # one run of bins a side
    index = first[side] + np.clip((a * scale[side]).astype(np.intp), 0, bins[side] - 1)
    total = int(bins.sum())
    at, x, y = index[out], d[out], grey[out]
    s0 = np.bincount(at, minlength=total).astype(float)
    sx, sy = np.bincount(at, x, total), np.bincount(at, y, total)
    sxx, sxy = np.bincount(at, x * x, total), np.bincount(at, x * y, total)
    with np.errstate(invalid="ignore", divide="ignore"):
        xm, ym = sx / s0, sy / s0
        var = sxx - s0 * xm * xm
        slope = np.where(var > 0.25, (sxy - s0 * xm * ym) / var, 0.0)
        means = np.bincount(side[out], y, 4) / count
    few = s0 < 3
    ym[few], slope[few], xm[few] = np.repeat(means, bins)[few], 0.0, 0.0
    return ym[index] + slope[index] * (d - xm[index]), count >= 4


def level_edges(sub: np.ndarray, corners: np.ndarray, spreads: np.ndarray, to_ideal=None):
    """``corners`` (4, 2) with each sharp side's line refitted (see the module), in the
    coordinates of ``corners`` (sub-image pixels, or ideal ones through ``to_ideal``); a side
    whose fit is not possible keeps its line, and the corners come back unchanged when no
    side is refitted. The four sides at once: their band's pixels in one flat array with
    each one's side."""
    spreads = np.asarray(spreads)
    sharp = (spreads <= REFIT_SPREAD) | ((spreads <= REFIT_ROUGH_SPREAD)
                                         & (spreads[[2, 3, 0, 1]] <= REFIT_SPREAD))  # fmt: skip
    if not sharp.any():
        return corners
    h, w = sub.shape
    t, length, normal = _frames(corners)
    pts = np.asarray(corners, dtype=float)
    lo = np.floor(pts.min(axis=0) - BAND_OUT - 1).astype(int)
    hi = np.ceil(pts.max(axis=0) + BAND_OUT + 1).astype(int)
    c0, r0, c1, r1 = max(lo[0], 0), max(lo[1], 0), min(hi[0], w), min(hi[1], h)
    if c1 - c0 < 3 or r1 - r0 < 3:
        return corners
    u = np.tile(np.arange(c0, c1) + 0.5, r1 - r0)
    n = np.repeat(np.arange(r0, r1) + 0.5, c1 - c0)
    if to_ideal is not None:
        u, n = to_ideal(u, n)
    T, N, L = np.array(t), np.array(normal), np.array(length)
    xy = np.vstack([u, n])
    d = N @ xy - np.sum(N * pts, axis=1)[:, None]  # (4, P): outside positive
    a = T @ xy - np.sum(T * pts, axis=1)[:, None]
    trim = np.minimum(1.5, 0.2 * L)[:, None]
    sel = (d >= -BAND_IN) & (d <= BAND_OUT) & (a >= trim) & (a <= L[:, None] - trim)
    side, pix = np.nonzero(sel & sharp[:, None])
    d, a = d[side, pix], a[side, pix]
    grey = sub[r0:r1, c0:c1].ravel()[pix].astype(float)
    inside = d < -1.0
    count, n_in = np.bincount(side, minlength=4), np.bincount(side[inside], minlength=4)
    ok = sharp & (count >= 12) & (n_in >= 3)
    if not ok.any():
        return corners
    target = np.bincount(side[inside], grey[inside], 4) / np.maximum(n_in, 1)
    ground, measured = _ground(side, a, d, grey, L)
    contrast = ground - target[side]
    ok &= measured & (np.bincount(side, contrast, 4) > 4.0 * count)
    cover = np.clip((ground - grey) / np.maximum(contrast, 1.0), -0.5, 1.5)
    # a pixel's coverage is as certain as its contrast: where the ground beside the side is
    # as dark as the target (a neighbour touching it) the pixels say nothing of the edge
    typical = np.bincount(side, contrast, 4) / np.maximum(count, 1)
    share = np.clip(contrast / np.maximum(typical[side], 1.0), 0.0, 1.0)
    weight = np.where(share < LOW_CONTRAST, 0.0, share * share)
    e, slope = _fit_lines(side, a - 0.5 * L[side], d, cover, N, ok, weight)
    ok &= np.isfinite(e) & (np.abs(e) < 1.5) & (np.abs(slope) < 0.2)
    if not ok.any():
        return corners
    e, slope = np.where(ok, e - slope * 0.5 * L, 0.0), np.where(ok, slope, 0.0)
    # side k's line d = e + s a in its frame: a point and a direction
    p = pts + e[:, None] * N
    v = T + slope[:, None] * N
    new = []
    for k in range(4):  # corner k: the lines of sides k-1 and k
        den = v[k - 1, 0] * v[k, 1] - v[k - 1, 1] * v[k, 0]
        if abs(den) < 1e-9:
            return corners
        s = ((p[k, 0] - p[k - 1, 0]) * v[k, 1] - (p[k, 1] - p[k - 1, 1]) * v[k, 0]) / den
        new.append(p[k - 1] + s * v[k - 1])
    return np.array(new)


def _fit_lines(side, a, d, cover, N, ok, weight):
    """``(e, s)`` (4,) of each side's line ``d = e + s a`` (``a`` centred on the side) fitted
    by Gauss-Newton to the coverages of its pixels (``side`` (P,) says whose, ``weight``
    (P,) how much each counts; only the sides ``ok`` are fitted); NaN where the normal
    equations are singular."""
    nu, nn = N[side, 0], N[side, 1]
    weight = weight * ok[side]
    e, s = np.zeros(4), np.zeros(4)

    def sums(values):
        return np.bincount(side, values, 4)

    for _ in range(ITERATIONS):
        model, slope = pixel_coverage(e[side] + s[side] * a - d, nu, nn)
        ja = slope
        jb = ja * a
        r = cover - model
        wa, wb = weight * ja, weight * jb  # weighted least squares: J^T W J, J^T W r
        m00, m01, m11 = sums(wa * ja), sums(wa * jb), sums(wb * jb)
        g0, g1 = sums(wa * r), sums(wb * r)
        det = m00 * m11 - m01 * m01
        with np.errstate(invalid="ignore", divide="ignore"):
            bad = ~(det > 1e-9 * np.maximum(m00 * m11, 1e-12))
            de = np.clip((m11 * g0 - m01 * g1) / det, -MAX_STEP, MAX_STEP)
            ds = (m00 * g1 - m01 * g0) / det
        de[bad], ds[bad] = 0.0, 0.0
        e, s = e + de, s + ds
        if np.all(np.abs(de) < 1e-3):
            break
    e[bad] = np.nan
    return e, s
