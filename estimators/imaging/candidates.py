"""One search region of the detector: its seeds, their components, the corner fits and the
model scores (steps 2 to 5 of :func:`estimators.imaging.detector.detect`, docs/rendering.md
"Detector"; numpy only). The segmentation is :mod:`estimators.imaging.segmentation`, the
corners :mod:`estimators.imaging.corners`, the model :mod:`estimators.imaging.matching`.

A result is ``(confidence, corners (4, 2) ideal pixels, code status, corner shortfall,
sharpest side)``; the status is "plain" (not a coded target), "match" (the code read is the
target's), "other" (another code: not the target) or "unread"; the shortfall is the model
score's corner-fill term (estimators.imaging.matching.model_score: 0 for filled corners,
about 2 for a disc's); the sharpest side the smallest edge spread of the four [px].
"""

from __future__ import annotations

import math

import numpy as np

from .corners import FIRST_BAND, NEXT, REACH, initial_quad, refine_corners
from .edges import level_edges
from .lens import distort_pixels, undistort_pixels
from .matching import (
    area_scale,
    bilinear,
    corner_fill,
    magnification,
    model_score,
    plausible,
    read_code,
    shoelace,
    virtual,
)
from .refit import model_candidate
from .segmentation import (
    despeckle,
    filled_area,
    run_ends,
    run_moments,
    seed_component,
    seeds,
)

#: Largest eigenvalue ratio of a component's pixel covariance (in the levelled image, where
#: a square's is isotropic) still fitted as a square: pixel effects of small components, a
#: rectangle of aspect 2 has 4.
MAX_ANISOTROPY = 3.5
#: Image area of a candidate, in expected sides squared times the levelled-to-image area
#: scale (its extremes over the search region), beyond the size prior's tolerance: the
#: component's pixels of a blurred or small target, and the scale's change across the region.
AREA_RANGE = (0.4, 2.0)
#: Model fits (estimators.imaging.refit) per search region, at most: the seeds whose
#: components gave no candidate, the most contrasted first.
MAX_MODEL_FITS = 3
#: Allowance of a model fit's side ratio: MODEL_ASPECT + MODEL_ASPECT_PX / image side [px]
#: (the target's fits: 1.00 to 1.07 at 4 to 17 px; the clutter's rectangles: 1.3 to 1.8,
#: fitted as 1.14 to 1.25 below 9 px), its excess weighed MODEL_ASPECT_WEIGHT times the
#: component's (a fit to every pixel: half the spread of a covariance's ratio).
MODEL_ASPECT, MODEL_ASPECT_PX, MODEL_ASPECT_WEIGHT = 1.04, 0.3, 2.0
#: Smallest expected side [px] for the deeper cuts after a candidate not of the target's
#: shape (below it a deeper cut of a small rectangle of clutter is as square as the target).
DEEPER_CUT_SIDE = 10.0
#: Edge spread [px] of a sharp side (the target's: 0.5 to 0.8 px, unblurred; a dip of the
#: ground's texture: 1.5 px or more on every side).
SHARP_SIDE = 1.0
#: Largest corner-fill term of a component's candidate (its corner fit's, in sigmas) for
#: which the model fit is tried (the targets it rescues: at most 1.0; discs: about 2).
MAX_REFIT_SHORTFALL = 1.5
#: Smallest contrast of a previous detection's hint seed [grey levels].
MIN_HINT_CONTRAST = 10.0
#: Cuts between a seed's dark level (0) and its background (1), tried in turn while the
#: component is too large or its candidate not the target's shape: the mid-range, then
#: closer to the dark level (they split a target merged with dark ground); the last only
#: after a candidate with a sharp side (SHARP_SIDE).
CUTS = (0.5, 0.25, 0.12)


def read_margin(side: float) -> int:
    """Pixels the detector reads beyond a component [px] (the sides' widest bands)."""
    return int(math.ceil(min(0.5 * side, REACH))) + 3


def _interior(sub, corners, fractions=(0.25, 0.42, 0.58, 0.75)):
    """Bilinear samples (16,) of ``sub`` on a 4 x 4 grid inside the quadrilateral
    ``corners`` (bilinear interpolation of the corners at ``fractions`` of the sides)."""
    f = np.asarray(fractions)
    a, b = np.meshgrid(f, f)
    a, b = a.ravel()[:, None], b.ravel()[:, None]
    c = corners
    p = (1 - a) * (1 - b) * c[0] + a * (1 - b) * c[1] + a * b * c[2] + (1 - a) * b * c[3]
    return bilinear(sub, p[:, 0], p[:, 1])


def paint_code(sub: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """A copy of ``sub`` with a coded target's code area (its quadrilateral ``corners`` shrunk
    to 0.6 about the centroid: the 3 x 3 of its 5 x 5 cells) painted the grey of its border
    (the median of the pixels between 0.6 and 0.8): for a fit started from corners, with no
    component to fill (:func:`fill_holes`)."""
    centre = corners.mean(axis=0)
    u = np.arange(sub.shape[1]) + 0.5
    n = (np.arange(sub.shape[0]) + 0.5)[:, None]

    def inside(scale):
        q = centre + scale * (corners - centre)
        sign = 1.0 if shoelace(q[:, 0], q[:, 1]) >= 0.0 else -1.0
        mask = np.ones(sub.shape, dtype=bool)
        for k in range(4):
            (u0, n0), (u1, n1) = q[k], q[(k + 1) % 4]
            mask &= sign * ((u1 - u0) * (n - n0) - (n1 - n0) * (u - u0)) >= 0.0
        return mask

    code, ring = inside(0.6), inside(0.8)
    ring &= ~code
    out = sub.copy()
    if ring.any():
        out[code] = float(np.median(sub[ring]))
    return out


def fill_holes(sub: np.ndarray, runs) -> np.ndarray:
    """A copy of ``sub`` whose pixels between a component's runs on the same row (its holes:
    a coded target's light cells inside its dark border) are painted the component's median
    grey: the corner fit then sees the plain square the border outlines (the light cells, a
    cell inside, would cut the inner half of the border's edge profiles)."""
    row, start, end = runs
    out = sub.copy()
    dark = float(np.median(np.concatenate([sub[r, s:e] for r, s, e in
                                           zip(row.tolist(), start.tolist(), end.tolist())])))
    same = np.flatnonzero(row[1:] == row[:-1])  # a run followed by another on its row
    for k in same.tolist():
        out[int(row[k]), int(end[k]) : int(start[k + 1])] = dark
    return out


def levelled_covariance(cov: np.ndarray, centre, R_vc, cam) -> np.ndarray:
    """The pixel covariance ``cov`` (2 x 2, image) of a region at ``centre`` (u, n) as the
    levelled image sees it: ``J cov J^T``, ``J`` the Jacobian there of the levelling
    homography ``G = K R_vc K^-1`` (eq 37): ``J = (G[:2, :2] - q G[2, :2]) / w`` with
    ``w = G[2] . p`` and ``q`` the levelled point (a square is isotropic in the levelled
    image whatever the tilt)."""
    K = np.array([[cam.fu, 0.0, cam.u0], [0.0, cam.fn, cam.n0], [0.0, 0.0, 1.0]])
    Kinv = np.array([[1.0 / cam.fu, 0.0, -cam.u0 / cam.fu], [0.0, 1.0 / cam.fn, -cam.n0 / cam.fn],
                     [0.0, 0.0, 1.0]])  # fmt: skip
    G = K @ np.asarray(R_vc, dtype=float) @ Kinv
    p = np.array([centre[0], centre[1], 1.0])
    g = G @ p
    if not g[2] > 1e-9:
        return cov
    q = g[:2] / g[2]
    J = (G[:2, :2] - np.outer(q, G[2, :2])) / g[2]
    return J @ cov @ J.T


def analyse(img, runs, side, R_vc, cam, lens, code_id, size_tolerance, background,
            texture=0.0, trace=None, start_quad=None, model_aspect=None):  # fmt: skip
    """(confidence, corners (4, 2) ideal pixels, code status, ...) of one
    component given by its row runs (image coordinates), or None; or, with ``start_quad``
    (ideal corners, e.g. the previous detection's) and no runs, of the corner fit started
    there.

    Status: "plain" (not a coded target), "match" (the code read is the target's), "other"
    (another code: not the target), "unread" or "small". First cheap tests on the runs: the
    second moments (a square's covariance is isotropic, a rectangle of aspect a has a^2) and
    the first quadrilateral's plausibility; only then the corner fit.
    """
    h, w = img.shape
    margin = read_margin(side)  # room for blurred sides' bands
    aspect = 1.0  # of the component's levelled covariance
    if start_quad is not None:
        quad = np.asarray(start_quad, dtype=float)
        centre = tuple(quad.mean(axis=0).tolist())
        filled = abs(shoelace(quad[:, 0], quad[:, 1]))
        a0, a1 = max(int(quad[:, 1].min()) - margin, 0), min(int(quad[:, 1].max()) + 1 + margin, h)
        b0, b1 = max(int(quad[:, 0].min()) - margin, 0), min(int(quad[:, 0].max()) + 1 + margin, w)
    else:
        row, start, end = runs
        area, centre, cov = run_moments(row, start, end)
        if area < 6:
            return None
        if R_vc is not None:
            cov = levelled_covariance(cov, centre, R_vc, cam)
        half_trace = 0.5 * (cov[0, 0] + cov[1, 1])
        dev = math.hypot(0.5 * (cov[0, 0] - cov[1, 1]), cov[0, 1])
        if not half_trace - dev > 0 or (half_trace + dev) / (half_trace - dev) > MAX_ANISOTROPY:
            ratio = (half_trace + dev) / max(half_trace - dev, 1e-9)
            return _note(trace, f"anisotropic {ratio:.1f} area {area:.0f}", centre)
        aspect = math.sqrt((half_trace + dev) / (half_trace - dev))
        filled = filled_area(row, start, end)
        quad = initial_quad(run_ends(row, start, end), np.array(centre))
        if quad is None or not plausible(quad, filled, side, R_vc, cam):
            return _note(trace, "first quadrilateral", centre)
        a0, a1 = max(int(row[0]) - margin, 0), min(int(row[-1]) + 1 + margin, h)
        b0, b1 = max(int(start.min()) - margin, 0), min(int(end.max()) + margin, w)
    sub = despeckle(img[a0:a1, b0:b1]).astype(np.float32)
    if code_id >= 0 and start_quad is None:
        sub = fill_holes(sub, (row - a0, start - b0, end - b0))
    elif code_id >= 0:
        sub = paint_code(sub, np.asarray(start_quad, dtype=float) - (b0, a0))
    quad = quad - (b0, a0)

    def to_ideal(u, n):  # sub-image pixel centres -> ideal pinhole, sub-image frame
        iu, inn = undistort_pixels(u + b0, n + a0, cam, lens)
        return iu - b0, inn - a0

    ideal = None if lens.is_zero else to_ideal
    if ideal is not None and start_quad is None:
        quad = np.column_stack(to_ideal(quad[:, 0], quad[:, 1]))
    band = FIRST_BAND
    fit = refine_corners(sub, quad, True, ideal, band)
    if fit is None or not np.all(np.isfinite(fit[0])):
        return _note(trace, "corner fit", centre)
    corners = level_edges(sub, fit[0], fit[1], ideal)
    if np.max(np.hypot(*(corners - quad).T)) > 0.35 * side + 2.0 + 2.0 * float(fit[1].max()):
        return _note(trace, "fit ran away", centre)
    return score_corners(img, sub, (a0, b0), corners, fit[1], filled, aspect, side, R_vc, cam,
                         lens, code_id, size_tolerance, background, texture, trace, centre,
                         model_aspect)  # fmt: skip


def score_corners(img, sub, origin, corners, spreads, filled, aspect, side, R_vc, cam, lens,
                  code_id, size_tolerance, background, texture, trace, centre,
                  model_aspect=None):  # fmt: skip
    """(confidence, corners (4, 2) ideal pixels, code status, ...) of fitted
    corners (ideal pixels of the sub-image ``sub`` at ``origin = (row, col)`` of ``img``) and
    their sides' spreads (4,) [px]: the interior's level (or the code read), the corner fill,
    the model score.
    ``aspect`` is the component's levelled elongation; ``model_aspect``, when the corners
    come from the model fit (estimators.imaging.refit), the fitted rectangle's side ratio
    (>= 1), which takes its place with the tighter allowance of a fit to every pixel."""
    a0, b0 = origin
    raw = corners if lens.is_zero else np.column_stack(
        distort_pixels(corners[:, 0] + b0, corners[:, 1] + a0, cam, lens)) - (b0, a0)  # fmt: skip
    inside = np.sort(_interior(sub, raw))
    level = float(0.5 * (inside[7] + inside[8]))
    status, uniformity = "plain", 0.0
    corners = corners + np.array([b0, a0], dtype=float)
    if code_id >= 0:
        oriented = corners if shoelace(corners[:, 0], corners[:, 1]) < 0 else corners[::-1]
        reading, dark = read_code(img, oriented, background, cam, lens)
        level = dark if math.isfinite(dark) else float(inside[3])
        if reading is None:
            status = "unread" if math.isfinite(dark) else "small"  # too small to be read
        else:
            status = "match" if reading[0] == code_id else "other"
    elif min(np.hypot(*(raw[NEXT] - raw).T)) >= 6.0:
        # the interior's robust spread (interquartile range / 1.35) over the contrast
        uniformity = float(inside[12] - inside[3]) / 1.35 / max(background - level, 1.0)
    fill = corner_fill(sub, raw, level, background)
    levelled = None if R_vc is None else virtual(corners, R_vc, cam)
    mag = 1.0 if levelled is None else magnification(corners, levelled)
    # the allowance of a square's elongation: pixel effects as 1 / side, and the motion blur
    # the sides' spreads show (a motion M across two sides spreads them by M / sqrt(12))
    image_side = math.sqrt(max(abs(shoelace(raw[:, 0], raw[:, 1])), 1.0))
    allowed = 1.12 + (0.8 + 1.7 * float(spreads.max() - spreads.min())) / image_side
    excess = max(0.0, aspect - allowed)
    if model_aspect is not None:  # the targets' fits measure 1.00 to 1.07 (4 to 17 px sides)
        allowed = MODEL_ASPECT + MODEL_ASPECT_PX / image_side
        excess = MODEL_ASPECT_WEIGHT * max(0.0, model_aspect - allowed)
    terms: dict = {}
    score = model_score(corners, filled, side, R_vc, cam, fill, size_tolerance, uniformity,
                        mag, terms, background - level, float(spreads.mean()), texture,
                        excess)  # fmt: skip
    if trace is not None:
        trace.append(dict(stage="scored", centre=centre, score=score, status=status,
                          spreads=spreads.round(2).tolist(), contrast=background - level,
                          ground_texture=texture, aspect=aspect,
                          spread_inside=uniformity, **terms))  # fmt: skip
    shortfall = terms.get("fill", 0.0)  # none: a degenerate quadrilateral
    return score, corners, status, shortfall, float(spreads.min())


def _note(trace, stage, centre):
    """Record why a component was dropped (when tracing); None."""
    if trace is not None:
        trace.append(dict(stage=stage, centre=centre))
    return None


def hint_seed(work: np.ndarray, corners: np.ndarray, need_contrast: bool = True):
    """A seed ``(row, col, dark, ground, contrast)`` at the centroid of a previous detection's
    corners (4, 2), or None: its dark level the median of nine samples inside them (a 3 x 3
    grid from 0.3 to 0.7 of the sides), its ground the median of twelve on the quadrilateral
    grown 1.6 times about the centroid (0.3 of a side outside it)."""
    c = np.asarray(corners, dtype=float)
    centre = c.mean(axis=0)
    f = np.array([0.3, 0.5, 0.7])
    a, b = (v.ravel()[:, None] for v in np.meshgrid(f, f))
    inner = (1 - a) * (1 - b) * c[0] + a * (1 - b) * c[1] + a * b * c[2] + (1 - a) * b * c[3]
    t = np.array([0.0, 1 / 3, 2 / 3])[:, None]
    grown = centre + 1.6 * (c - centre)
    ring = np.vstack([grown[k] + t * (grown[(k + 1) % 4] - grown[k]) for k in range(4)])
    grey = bilinear(work, *np.vstack([inner, ring]).T)
    dark, ground = float(np.median(grey[:9])), float(np.median(grey[9:]))
    if need_contrast and not ground - dark >= MIN_HINT_CONTRAST:
        return None
    return int(centre[1]), int(centre[0]), dark, ground, ground - dark


def hint_ground(work: np.ndarray, corners) -> float:
    """The ground's grey around a previous detection (:func:`hint_seed`'s ring)."""
    spot = hint_seed(work, corners, need_contrast=False)
    return spot[3]


def search_region(work, box, full, side, R_vc, cam, lens, code_id, size_tolerance, accept, trace,
                  hint=None):  # fmt: skip
    """The candidates of one search region: (results, truncated, rejected by their code).

    Seeds: the ``hint`` first (the corners of the previous detection: :func:`hint_seed`),
    then those of the region (segmentation.seeds), the most contrasted first; around each,
    the component of the cut at CUTS[0] between the seed's dark level and its ground, and
    the deeper cut CUTS[1] when that one is larger than a target can be or its first
    quadrilateral is not plausible (a target merged with dark ground or a neighbour). The
    search ends at the first candidate of confidence ``accept`` (a coded target's: whose
    code reads as the target's)."""
    h, w = work.shape
    r0, r1, c0, c1 = box
    lo, hi = area_scale(R_vc, cam, box)
    tol = 1.0 + size_tolerance
    area_range = (AREA_RANGE[0] * lo * side**2 / tol**2, AREA_RANGE[1] * hi * side**2 * tol**2)
    side_min, side_max = side * math.sqrt(lo) / tol, side * math.sqrt(hi) * tol
    state = {"texture": 0.0}

    def all_spots():  # the hint, then the region's seeds (searched only when needed)
        if hint is not None:
            spot = hint_seed(work, hint)
            if spot is not None and r0 <= spot[0] < r1 and c0 <= spot[1] < c1:
                yield spot
        texture, spots = seeds(work[r0:r1, c0:c1], side * math.sqrt(lo), side_min, side_max,
                               guard=full)  # fmt: skip
        state["texture"] = texture
        for sr, sc, dark, ground, contrast in spots:
            yield sr + r0, sc + c0, dark, ground, contrast

    radius = int(math.ceil(0.9 * side_max)) + 3  # a rotated square's half diagonal, and more
    found, truncated, rejected, done, fits = [], False, 0, [], 0
    for sr, sc, dark, background, _ in all_spots():
        if any(b[0] <= sr < b[1] and b[2] <= sc < b[3] for b in done):
            continue  # inside a component already examined
        centre, refit, before = (sc + 0.5, sr + 0.5), True, len(found)
        sharp = False  # a candidate of this seed with a side as sharp as the target's
        for cut in CUTS:
            if cut == CUTS[-1] and not sharp:
                break  # the deepest cut only splits a sharp object from dark ground
            comp = seed_component(work, (sr, sc), radius, dark + cut * (background - dark), box)
            if comp is None:
                _note(trace, "seed not dark", (sc, sr))
                refit = False
                break
            rows, starts, ends, too_large = comp
            bounds = (int(rows[0]), int(rows[-1]) + 1, int(starts.min()), int(ends.max()))
            if too_large:
                _note(trace, f"larger than the window at cut {cut}", (sc, sr))
                refit = False  # a larger dark object: a robust fit would find a corner of it
                continue
            if bounds[0] == 0 or bounds[2] == 0 or bounds[1] == h or bounds[3] == w:
                _note(trace, "at the image border", (sc, sr))
                truncated, refit = True, False
                break
            if not full and (bounds[0] == r0 or bounds[2] == c0 or bounds[1] == r1
                             or bounds[3] == c1):  # fmt: skip
                break
            area = float((ends - starts).sum())
            if not area_range[0] <= area <= area_range[1]:
                _note(trace, f"area {area:.0f} px", (sc, sr))
                if area > area_range[1]:
                    continue
                refit = False  # smaller than a target can be
                break
            centre = (0.5 * (bounds[2] + bounds[3]), 0.5 * (bounds[0] + bounds[1]))
            result = analyse(work, (rows, starts, ends), side, R_vc, cam, lens, code_id,
                              size_tolerance, background, state["texture"], trace)  # fmt: skip
            if result is None:
                continue
            done.append(bounds)
            if result[2] == "other":
                rejected += 1  # another object's code: never the target
                refit = False
                break
            found.append(result)
            if result[3] > MAX_REFIT_SHORTFALL:
                refit = False  # its corners are not filled: a round object, not a square
                break
            if result[0] >= accept or result[4] > SHARP_SIDE or side < DEEPER_CUT_SIDE:
                break
            # not the target's shape, with a side as sharp as the target's: a sharp object
            # merged with dark ground, which a deeper cut may split off (a dip of the
            # texture has no sharp side: its deeper cuts would be dips of their own)
            sharp = True
        if refit and fits < MAX_MODEL_FITS and not any(r[0] >= accept for r in found[before:]):
            # no component of this seed would do: the model of the target's image fitted
            # around it (merged with dark ground, too small or too blurred for line fits)
            fits += 1
            result = model_candidate(work, centre, side, R_vc, cam, lens, code_id,
                                     size_tolerance, state["texture"], box, trace, analyse,
                                     score_corners)  # fmt: skip
            if result is not None and result[2] == "other":
                rejected += 1
            elif result is not None:
                found.append(result)
        if any(r[0] >= accept and (code_id < 0 or r[2] == "match") for r in found):
            break  # an answer (a coded target's only where its code reads as the target's)
    else:
        if hint is not None and not any(r[0] >= accept for r in found):
            # tracking and no component would do (the target merged with a neighbour of its
            # grey, a twin it walks over; a shadow across it): the corner fit started on the
            # previous detection's corners, which needs no component
            result = analyse(work, None, side, R_vc, cam, lens, code_id, size_tolerance,
                             hint_ground(work, hint), 0.0, trace, start_quad=hint)  # fmt: skip
            if result is not None and result[2] != "other":
                found.append(result)
    return found, truncated, rejected
