"""The candidate of a model fit around a seed (numpy only): where the seed's components gave
no candidate of enough confidence (a target merged with dark ground at every cut, too small
or too blurred for four line fits), the image of the target's known square is fitted to the
window around it (:mod:`estimators.imaging.model_fit`), and the corners so found are scored
as the components' are (:func:`estimators.imaging.candidates.score_corners`): those of a
target large enough for the line fits refined by them (started on the model's corners, no
component needed), those of a small one the model's own.

Part of step 4 of :func:`estimators.imaging.detector.detect` (docs/rendering.md "Detector").
"""

from __future__ import annotations

import math

import numpy as np

from .lens import distort_pixels, undistort_pixels
from .matching import bilinear, shoelace
from .model_fit import Window, fit, heading, levelling, start, to_levelled
from .segmentation import despeckle

#: Image side [px] from which the model's corners are refined by the line fits, which then
#: decide: the model's own corners are a rectangle by construction (its sides and angles
#: say nothing of the object's shape), so they are taken alone only where four line fits
#: cannot be made (a side of a few pixels).
LINE_FIT_SIDE = 8.0
#: Margin of the window beyond the target's half diagonal [px] (a blurred edge's profile, a
#: motion of ~5 px, and the seed's offset from the target's centre).
WINDOW_MARGIN = 4.0
#: Pixels along a side of a large target's window that the fit reads (every step-th).
WINDOW_PIXELS = 40
#: The surround of a fitted square: the outline grown RING_GROWTH times about the centre
#: (beyond the blur of its edges), and the largest share of its samples darker than halfway
#: from the fitted ground to the target (the robust fit ignores what is not a square: an
#: elongated or larger object, a blob of dark ground the square would be carved from).
RING_GROWTH, MAX_DARK_RING = 1.4, 0.1


def image_scale(G: np.ndarray, centre) -> float:
    """Levelled pixels per image pixel at ``centre`` (the square root of the levelling's
    Jacobian determinant there)."""
    p = G @ np.array([centre[0], centre[1], 1.0])
    q = p[:2] / p[2]
    J = (G[:2, :2] - np.outer(q, G[2, :2])) / p[2]
    return math.sqrt(abs(float(np.linalg.det(J))))


def model_candidate(work, centre, side, R_vc, cam, lens, code_id, size_tolerance, texture,
                    bounds, trace=None, analyse=None, score=None):  # fmt: skip
    """(confidence, corners (4, 2) ideal pixels, code status, corner shortfall) of the model
    fit around ``centre = (u, n)`` [px] in the dark-target image ``work``, or None (the
    window leaves ``bounds = (r0, r1, c0, c1)``, the fit fails). ``analyse`` and ``score`` are
    :func:`estimators.imaging.candidates.analyse` and ``score_corners`` (passed in: this
    module sits below that one)."""
    h, w = work.shape
    G = levelling(R_vc, cam)
    ideal = None if lens.is_zero else (lambda u, n: undistort_pixels(u, n, cam, lens))
    cu, cn = (float(v) for v in centre)
    if ideal is not None:
        cu, cn = (float(v) for v in ideal(np.array([cu]), np.array([cn])))
    image_side = side / max(image_scale(G, (cu, cn)), 1e-3)
    radius = int(math.ceil(0.75 * image_side * (1.0 + size_tolerance) + WINDOW_MARGIN))
    r0, c0 = int(centre[1]) - radius, int(centre[0]) - radius
    r1, c1 = int(centre[1]) + radius + 1, int(centre[0]) + radius + 1
    if r0 < max(bounds[0], 0) or c0 < max(bounds[2], 0) or r1 > min(bounds[1], h) \
            or c1 > min(bounds[3], w):  # fmt: skip
        return _note(trace, "model window leaves the region", centre)
    sub = despeckle(work[r0:r1, c0:c1])
    psi = heading(sub, G, (cu, cn))
    # the corners of a target of LINE_FIT_SIDE or more are refined by the line fits: its
    # model fit needs only their capture range, and every step-th pixel gives it
    step = 1 if image_side < LINE_FIT_SIDE else max(1, round((2 * radius + 1) / WINDOW_PIXELS))
    win = Window(sub, (r0, c0), ideal, step)
    res = fit(win, G, start(to_levelled(G, [(cu, cn)])[0], 0.5 * side, psi), 0.5 * side)
    if res is None:
        return _note(trace, "model fit", centre)
    corners = res["corners"]
    if np.max(np.hypot(corners[:, 0] - cu, corners[:, 1] - cn)) > radius:
        return _note(trace, "model fit ran away", centre)
    fitted_side = math.sqrt(abs(shoelace(corners[:, 0], corners[:, 1])))
    if dark_surround(work, corners, res["ground"], res["contrast"], cam, lens) > MAX_DARK_RING:
        return _note(trace, "model: dark around the square", centre)
    if trace is not None:
        trace.append(dict(stage="model", centre=centre, blur=res["blur"].round(2).tolist(),
                          contrast=round(res["contrast"], 1), aspect=round(res["aspect"], 3),
                          iterations=res["iterations"]))  # fmt: skip
    aspect = max(res["aspect"], 1.0 / res["aspect"])  # of the fitted rectangle
    if fitted_side >= LINE_FIT_SIDE:  # the line fits started on the model's corners decide
        return analyse(work, None, side, R_vc, cam, lens, code_id, size_tolerance,
                       res["ground"], texture, trace, start_quad=corners,
                       model_aspect=aspect)  # fmt: skip
    local = corners - (c0, r0)
    return score(work, sub.astype(np.float32), (r0, c0), local, np.asarray(res["blur"]),
                 abs(shoelace(corners[:, 0], corners[:, 1])), 1.0, side, R_vc, cam, lens,
                 code_id, size_tolerance, res["ground"], texture, trace, centre,
                 model_aspect=aspect)  # fmt: skip


def dark_surround(work, corners, ground: float, contrast: float, cam, lens) -> float:
    """Share of 32 samples on the outline of ``corners`` (4, 2; ideal pixels) grown
    RING_GROWTH times about its centroid (8 a side) darker than ``ground - contrast / 2``."""
    centre = corners.mean(axis=0)
    grown = centre + RING_GROWTH * (corners - centre)
    t = (np.arange(8) / 8.0)[:, None]
    ring = np.vstack([grown[k] + t * (grown[(k + 1) % 4] - grown[k]) for k in range(4)])
    u, n = ring[:, 0], ring[:, 1]
    if not lens.is_zero:
        u, n = distort_pixels(u, n, cam, lens)
    return float(np.mean(bilinear(work, u, n) < ground - 0.5 * contrast))


def _note(trace, stage, centre):
    if trace is not None:
        trace.append(dict(stage=stage, centre=centre))
    return None
