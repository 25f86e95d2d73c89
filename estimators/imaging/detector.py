"""Detection of the square target in a grey camera image, to sub-pixel accuracy (numpy only),
from what a real UAV knows: the image, the calibrated intrinsics and lens, the attitude
estimate (``R_vc``), the altimeter (the expected side) and the target's model (its size, its
polarity, its code when coded). Nothing of the renderer: not its contrast, blur or lighting.

Pixel convention (as estimators.imaging.scene): the image is
``img[row, col] = img[n_index, u_index]`` and pixel (col ``i``, row ``j``) covers
``u in [i, i+1)``, ``n in [j, j+1)``, centre ``(i + 0.5, j + 0.5)``; the vertices are
returned in these continuous coordinates as ideal pinhole pixels (the calibrated lens
removed), those of the geometric camera (eq 32-33).

Steps (docs/rendering.md "Detector"); one search region (2 to 5) is
:mod:`estimators.imaging.candidates` (the seeds and components
:mod:`estimators.imaging.segmentation`, the corners :mod:`estimators.imaging.corners`, the
model matching :mod:`estimators.imaging.matching`); the search and the choice (1, 6) here:

1. **search region**: around the previous detection (or a prediction of it) first, else the
   whole image; the whole image also when the region gives no candidate of confidence
   >= ROI_CONFIDENCE;
2. **seeds**: dark spots of the target's size on a grid of block means, ranked by their
   contrast to the ground just around them (measured, not known) and the flatness of their
   floor; spots no deeper than the ground's own texture (a multiple of its measured spread)
   are not seeds;
3. **components**: around each seed, the row-run component of the cut halfway between the
   seed's dark level and its ground, or, when that one is larger than a target can be or
   not plausible, the cut closer to the dark level (a target merged with dark ground);
   components far from the expected area in the image (tilt and the altimeter's error
   allowed for) are dropped, those touching the image border mark the target as truncated;
4. **corners**: a first quadrilateral from the extreme boundary points, then gradient-weighted
   side lines in bands that follow the blur each side shows, in ideal coordinates;
5. **model matching** in the levelled image (eq 37, with the attitude estimate): size within
   the prior's tolerance, equal sides, right angles, area, corner fill, a uniform interior;
   the code when the target is coded (a wrong code rejects the candidate, an unreadable one
   falls back to the outline);
6. **choice and order**: the best candidate, ties broken by the distance to the previous
   detection (the temporal gate); a coded target only where its code reads as the target's,
   or, while tracking, where the code cannot be read within the gate's width of the previous
   detection (never an outline alone at a first acquisition). The vertices run in the
   direction of the projection of the paper order (negative shoelace area in (u, n)); the
   first is the one closest to ``previous`` or, without one, the vertex farthest along
   ``(+u, -n)`` from the centroid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..parameters import CameraIntrinsics, LensDistortion
from .candidates import read_margin, search_region
from .lens import NO_DISTORTION
from .matching import shoelace

__all__ = ["DEFAULT_CAMERA", "Detection", "detect", "level_rotation", "read_margin", "search_box"]

#: The Camera FMU's default intrinsics (640 x 480, fu = fn = 500 px).
DEFAULT_CAMERA = CameraIntrinsics()

NAN4 = (math.nan,) * 4
#: Confidence a candidate in the region of interest needs to end the search there (else the
#: whole image is searched and the best of all is taken).
ROI_CONFIDENCE = 0.5
#: Width of the temporal gate, in sides (at least GATE_MIN_PX): the distance to the previous
#: detection that halves a candidate's rank.
GATE_SIDES, GATE_MIN_PX = 2.0, 24.0


@dataclass(frozen=True)
class Detection:
    """Result of :func:`detect`.

    ``detected``: the target was found; ``u``, ``n``: its four vertices [px] in the geometric
    camera's cyclic order (NaN when not detected); ``confidence`` in [0, 1]; ``reason``: why
    it was not detected ("" when it was); ``code``: the code read (-1: none, or not coded).
    """

    detected: bool
    u: tuple[float, float, float, float] = NAN4
    n: tuple[float, float, float, float] = NAN4
    confidence: float = 0.0
    reason: str = ""
    code: int = -1


def _fail(reason: str, confidence: float = 0.0) -> Detection:
    return Detection(False, NAN4, NAN4, float(confidence), reason)


def level_rotation(R_c, psi: float = 0.0) -> np.ndarray:
    """``R_vc`` for :func:`detect` from the camera axes: ``(Rz(psi) C)^T R_c``, C = diag(1, -1,
    -1), the rotation from the camera to a level camera looking straight down with heading
    ``psi``. With zero mount angles and the UAV heading it is
    ``estimators.vision.equations.virtual_rotation(phi, theta)`` (eq 37); any ``psi`` gives the
    same shape test (it only rotates the virtual image)."""
    c, s = math.cos(psi), math.sin(psi)
    virtual_axes = np.array([[c, s, 0.0], [s, -c, 0.0], [0.0, 0.0, -1.0]])  # Rz(psi) C
    return virtual_axes.T @ np.asarray(R_c, dtype=float)


def _order(corners: np.ndarray, previous: Detection | None) -> np.ndarray:
    """Cyclic order of the geometric camera (negative shoelace in (u, n)) and start vertex."""
    if shoelace(corners[:, 0], corners[:, 1]) > 0:
        corners = corners[::-1]
    shifts = [corners[[(k + j) % 4 for j in range(4)]] for k in range(4)]
    if previous is not None and previous.detected and np.all(np.isfinite(previous.u)):
        prev = np.column_stack([previous.u, previous.n])
        k = int(np.argmin([np.sum((s - prev) ** 2) for s in shifts]))
    else:
        rel = corners - corners.mean(axis=0)
        k = int(np.argmax(rel[:, 0] - rel[:, 1]))
    return shifts[k]


def detect(
    image,
    expected_side_px: float,
    *,
    polarity: int = -1,
    intrinsics: CameraIntrinsics = DEFAULT_CAMERA,
    distortion: LensDistortion = NO_DISTORTION,
    R_vc=None,
    previous: Detection | None = None,
    min_confidence: float = 0.3,
    code_id: int = -1,
    size_tolerance: float = 0.3,
    full_search: bool = True,
    trace: list | None = None,
) -> Detection:
    """Find the square target in ``image`` and its four vertices to sub-pixel accuracy.

    Parameters
    ----------
    image : ndarray of uint8, shape (height, width)
        ``img[n_index, u_index]`` (estimators.imaging.scene's convention).
    expected_side_px : float
        The prior on the target's side in the levelled image, ``fu 2 s / h`` with the
        altimeter's height ``h`` of the camera above the target's plane; trusted to within
        ``size_tolerance`` (relative).
    polarity : int
        -1: the target is darker than the ground around it, +1: brighter (the model's
        sign; its grey is not needed).
    intrinsics, distortion :
        The calibrated camera: pinhole (eq 33) and lens (Brown-Conrady).
    R_vc : array_like (3, 3), optional
        Real-to-virtual camera rotation from the attitude estimate
        (``estimators.vision.equations.virtual_rotation(phi, theta)``): the shape is then
        matched in the levelled image (tight tolerances); without it, in the image (for a
        camera close to level).
    previous : Detection, optional
        The last detection, or a prediction of it: searched around first, the temporal gate
        between candidates, and the start of the cyclic order.
    min_confidence : float
        Below this confidence the best candidate is rejected.
    code_id : int
        -1: the plain square; >= 0: the coded target ``fiducial.FAMILY[code_id]``.
    full_search : bool
        False: search only the region around ``previous`` (:func:`search_box`), never the
        whole image, and read no pixel outside that region plus ``side / 2 + 3`` px (for an
        image rendered only there; the caller searches the whole image when this fails).
    trace : list, optional
        Receives a dict per component examined: where it was dropped (``stage``) or its
        score and the score's terms (a diagnosis; benchmarks/bench_detection.py).

    Returns
    -------
    Detection; never raises for bad input (``detected = False`` and a reason).
    """
    try:
        return _detect(image, float(expected_side_px), int(polarity), intrinsics, distortion,
                       R_vc, previous, min_confidence, int(code_id), float(size_tolerance),
                       full_search, trace)  # fmt: skip
    except (ValueError, TypeError, FloatingPointError, IndexError, np.linalg.LinAlgError) as exc:
        return _fail(f"error: {exc}")


def search_box(previous: Detection | None, side: float, shape):
    """The region ``(r0, r1, c0, c1)`` searched first: the previous detection's bounding box
    plus a margin of one expected side (at least 16 px), clipped to the image of ``shape``;
    None without a previous detection or when the region is under 8 x 8 px."""
    if previous is None or not previous.detected:
        return None
    if not np.all(np.isfinite(previous.u + previous.n)):
        return None
    h, w = shape
    margin = max(float(side), 16.0)
    pu, pn = np.asarray(previous.u), np.asarray(previous.n)
    box = (
        max(int(pn.min() - margin), 0),
        min(int(pn.max() + margin) + 1, h),
        max(int(pu.min() - margin), 0),
        min(int(pu.max() + margin) + 1, w),
    )
    return box if box[1] - box[0] >= 8 and box[3] - box[2] >= 8 else None


def _gate(corners: np.ndarray, previous: Detection | None, side: float) -> float:
    """Rank factor of the temporal gate: ``1 / (1 + (d / g)^2)``, ``d`` the distance between
    the candidate's centroid and the previous detection's, ``g`` the gate width."""
    if previous is None or not previous.detected or not np.all(np.isfinite(previous.u)):
        return 1.0
    d = math.hypot(corners[:, 0].mean() - np.mean(previous.u),
                   corners[:, 1].mean() - np.mean(previous.n))  # fmt: skip
    g = max(GATE_SIDES * side, GATE_MIN_PX)
    return 1.0 / (1.0 + (d / g) ** 2)


def _detect(image, side, polarity, cam, lens, R_vc, previous, min_confidence, code_id,
            size_tolerance, full_search=True, trace=None) -> Detection:  # fmt: skip
    img = np.asarray(image)
    if img.ndim != 2 or img.dtype != np.uint8 or min(img.shape) < 8:
        return _fail("image must be a 2-D uint8 array of at least 8 x 8 pixels")
    if not (math.isfinite(side) and side > 0.0):
        return _fail("expected_side_px is not a finite positive number")
    if polarity not in (-1, 1):
        return _fail("polarity must be -1 (dark target) or +1 (bright target)")
    if R_vc is not None and not np.all(np.isfinite(np.asarray(R_vc, dtype=float))):
        return _fail("R_vc is not finite")
    if side < 3.0:
        return _fail(f"expected side {side:.1f} px is too small (< 3 px)")
    work = img if polarity < 0 else 255 - img
    h, w = img.shape
    box = search_box(previous, side, (h, w))
    if box is None and not full_search:
        return _fail("no search region around the previous detection")
    boxes = [] if box is None else [box]
    if full_search and (0, h, 0, w) not in boxes:
        boxes.append((0, h, 0, w))
    reason = "no candidate region of the expected size"
    for box in boxes:
        full = box == (0, h, 0, w)
        # a weak match near the previous detection may be a decoy: search the whole image
        accept = min_confidence if full else max(min_confidence, ROI_CONFIDENCE)
        hint = None if full else np.column_stack([previous.u, previous.n])
        found, truncated, rejected = search_region(work, box, full, side, R_vc, cam, lens,
                                                   code_id, size_tolerance, accept, trace, hint)
        good = [r for r in found if r[0] >= accept]
        pool = good if code_id < 0 else _identified(good, previous, side)
        if good and not pool:
            reason = ("the code is not read as the target's (no previous detection to follow: "
                      "no guess)")  # fmt: skip
            continue
        if pool:
            best = max(pool, key=lambda r: r[0] * _gate(r[1], previous, side))
            corners = _order(best[1], previous)
            return Detection(
                True,
                tuple(float(v) for v in corners[:, 0]),
                tuple(float(v) for v in corners[:, 1]),
                float(best[0]),
                "",
                code_id if best[2] == "match" else -1,
            )
        if found:
            best = max(r[0] for r in found)
            reason = f"no candidate matches the target model (best confidence {best:.2f})"
        elif rejected:
            reason = "the only candidates carry another code"
        if truncated and max((r[0] for r in found), default=0.0) < 0.05:
            reason = "a candidate touches the image border (target truncated?)"
    return _fail(reason)


def _identified(results, previous: Detection | None, side: float):
    """The candidates of a coded target that may be it: those whose code reads as the
    target's; when none does, and only while tracking (a previous detection), those whose
    code could not be read ("unread" at a range where it is readable, "small" below it)
    within the temporal gate's width of the previous detection. At a first acquisition an
    outline alone is never taken (a decoy identical in outline would be a guess)."""
    matched = [r for r in results if r[2] == "match"]
    if matched or previous is None or not previous.detected:
        return matched
    g = max(GATE_SIDES * side, GATE_MIN_PX)
    pu, pn = float(np.mean(previous.u)), float(np.mean(previous.n))
    return [r for r in results if r[2] in ("unread", "small")
            and math.hypot(r[1][:, 0].mean() - pu, r[1][:, 1].mean() - pn) <= g]  # fmt: skip
