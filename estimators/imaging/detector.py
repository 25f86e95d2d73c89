"""Detection of the square target in a grey camera image, to sub-pixel accuracy (numpy only).

Pixel convention (as estimators.imaging.scene): the image is
``img[row, col] = img[n_index, u_index]`` and pixel (col ``i``, row ``j``) covers
``u in [i, i+1)``, ``n in [j, j+1)``, centre ``(i + 0.5, j + 0.5)``; the vertices are
returned in these continuous coordinates, those of the geometric camera (eq 32-33).

Steps (docs/rendering.md); the segmentation (2, 3) is :mod:`estimators.imaging.segmentation`, the
corners (4) :mod:`estimators.imaging.corners`, the model matching and ordering (5, 6) are here:

1. **search region**: around the previous detection (its bounding box plus a margin of one
   target side, at least 16 px) when there is one, else the whole image; the whole image
   also when the region gives no candidate of confidence >= ROI_CONFIDENCE;
2. **segmentation**: a local background ``b`` (box mean of a sub-sampled grid of pixels over a
   window about four target sides wide) and the threshold ``b + contrast / 2``, halfway to the
   expected target grey: pixels darker (``contrast < 0``) or brighter than it are candidates;
3. **connected components** (4-connectivity) of the mask from its row runs: runs of adjacent
   rows that overlap are joined (vectorised search of the overlapping runs, then label
   propagation with pointer jumping). Components whose area is far from the expected
   ``side^2`` are dropped; those touching the image border are truncated (not detected);
4. **corners**: a first quadrilateral from the extreme boundary points (farthest from the
   centroid, farthest from that one, farthest on each side of their diagonal); then for each
   side a total-least-squares line through the pixel centres within ``edge_band`` px of it,
   weighted by the gradient component along the side's outward normal (the first moment of a
   symmetric edge profile: unbiased for the renderer's anti-aliased edges), iterated twice;
   the corners are the intersections of consecutive lines;
5. **model matching**: with the camera's tilt ``R_vc`` the corners are reprojected into the
   virtual (level) camera (eq 37), where the target is a square of side
   ``expected_side_px``; the confidence is the product of Gaussian scores of the relative size
   error, the side inequality, the largest deviation from a right angle and the fill ratio
   (component area over quadrilateral area, 1 for a square, pi/2 for a disc's inscribed
   quadrilateral). Without ``R_vc`` the same is done in the real image with wider tolerances;
6. **ordering**: the vertices run in the direction of the geometric camera's projection of
   the paper order (negative shoelace area in (u, n) for a camera above the target); the
   first is the one closest to ``previous`` (the cyclic shift of least squared distance) or,
   without one, the vertex farthest along ``(+u, -n)`` from the centroid (the geometric
   camera's vertex 1 when the target's heading is within 45 deg of the camera's).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..vision.equations import CameraIntrinsics
from .corners import initial_quad, refine_corners
from .segmentation import candidates

#: The Camera FMU's default intrinsics (640 x 480, fu = fn = 500 px).
DEFAULT_CAMERA = CameraIntrinsics()

NAN4 = (math.nan,) * 4
#: Confidence a candidate in the region of interest needs to end the search there (else the
#: whole image is searched and the best of all is taken).
ROI_CONFIDENCE = 0.5
#: Largest eigenvalue ratio of a component's pixel covariance still fitted as a square.
MAX_ANISOTROPY = 3.0


@dataclass(frozen=True)
class Detection:
    """Result of :func:`detect`.

    ``detected``: the target was found; ``u``, ``n``: its four vertices [px] in the geometric
    camera's cyclic order (NaN when not detected); ``confidence`` in [0, 1]; ``reason``: why
    it was not detected ("" when it was).
    """

    detected: bool
    u: tuple[float, float, float, float] = NAN4
    n: tuple[float, float, float, float] = NAN4
    confidence: float = 0.0
    reason: str = ""


def _fail(reason: str, confidence: float = 0.0) -> Detection:
    return Detection(False, NAN4, NAN4, float(confidence), reason)


def level_rotation(R_c, psi: float = 0.0) -> np.ndarray:
    """``R_vc`` for :func:`detect` from the camera axes: ``(Rz(psi) C)^T R_c``, C = diag(1, -1,
    -1), the rotation from the camera to a level camera looking straight down with heading
    ``psi``. With zero mount angles and the UAV heading it is
    ``estimators.vision.equations.virtual_rotation(phi, theta)`` (eq 37); any ``psi`` gives the same
    shape test (it only rotates the virtual image)."""
    c, s = math.cos(psi), math.sin(psi)
    virtual_axes = np.array([[c, s, 0.0], [s, -c, 0.0], [0.0, 0.0, -1.0]])  # Rz(psi) C
    return virtual_axes.T @ np.asarray(R_c, dtype=float)


# -- model matching ----------------------------------------------------------------------------


def _shoelace(u, n) -> float:
    return 0.5 * float(np.sum(u * np.roll(n, -1) - np.roll(u, -1) * n))


def _virtual(corners: np.ndarray, R_vc, cam: CameraIntrinsics):
    """Virtual-camera pixels of image points (eq 37), or None when a ray is not below."""
    rays = np.column_stack(
        [(corners[:, 0] - cam.u0) / cam.fu, (corners[:, 1] - cam.n0) / cam.fn, np.ones(4)]
    )
    mv = rays @ np.asarray(R_vc, dtype=float).T
    if not np.all(mv[:, 2] > 1e-9):
        return None
    beta = 1.0 / mv[:, 2]  # (eq 37)
    return np.column_stack([cam.u0 + cam.fu * beta * mv[:, 0], cam.n0 + cam.fn * beta * mv[:, 1]])


def _bilinear(img: np.ndarray, u: np.ndarray, n: np.ndarray) -> np.ndarray:
    """Bilinear samples of ``img`` at continuous (u, n) (pixel centres at +0.5), clamped."""
    x = np.clip(u - 0.5, 0.0, img.shape[1] - 1.001)
    y = np.clip(n - 0.5, 0.0, img.shape[0] - 1.001)
    i, j = y.astype(int), x.astype(int)
    fy, fx = y - i, x - j
    top = img[i, j] * (1 - fx) + img[i, j + 1] * fx
    bottom = img[i + 1, j] * (1 - fx) + img[i + 1, j + 1] * fx
    return top * (1 - fy) + bottom * fy


def corner_fill(sub: np.ndarray, corners: np.ndarray, inner: np.ndarray, depth: float = 1.2):
    """How filled the four corners are, in [0, 1]: 1 for a square, near 0 for the
    quadrilateral fitted around a disc (its corners lie outside the disc).

    Grey levels are mapped to ``e = (grey - background) / (level - background)`` (background:
    median of the sub-image's outer frame; level: median of the ``inner`` pixels). At each
    corner, ``c_k = e`` at ``depth`` px inside along the direction to the centroid; at each
    side's midpoint, ``m_k = e`` at ``depth / sqrt(2)`` px inside (the corner point's distance
    to both sides). A sharp or blurred corner of two straight edges has ``c_k ~ m_{k-1} m_k``
    (the product of the two edge profiles), so the result is ``mean(c_k / (m_{k-1} m_k))``,
    clipped: independent of the blur.
    """
    frame = np.concatenate([sub[0], sub[-1], sub[1:-1, 0], sub[1:-1, -1]])
    background = float(np.median(frame))
    level = float(np.median(sub[inner])) if np.any(inner) else background
    if abs(level - background) < 1e-6:
        return 0.0
    centre = corners.mean(axis=0)
    d = centre - corners
    d /= np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-9)[:, None]
    mid = 0.5 * (corners + np.roll(corners, -1, axis=0))  # midpoint of side k (k -> k+1)
    m = centre - mid
    m /= np.maximum(np.hypot(m[:, 0], m[:, 1]), 1e-9)[:, None]
    p = np.vstack([corners + depth * d, mid + (depth / math.sqrt(2.0)) * m])
    e = (_bilinear(sub, p[:, 0], p[:, 1]) - background) / (level - background)
    c, side = e[:4], np.clip(e[4:], 0.05, 1.0)
    return float(np.clip(np.mean(c / (np.roll(side, 1) * side)), 0.0, 1.0))


def model_score(
    corners: np.ndarray,
    area_px: float,
    expected_side_px: float,
    R_vc=None,
    cam: CameraIntrinsics = DEFAULT_CAMERA,
    fill: float = 1.0,
) -> float:
    """Confidence in [0, 1] that the quadrilateral ``corners`` (4, 2) is the target.

    Product of ``exp(-x^2 / 2)`` over: ``ln(mean side / expected) / sigma_size``,
    ``(max side - min side) / mean side / sigma_sides``, ``max |angle - 90 deg| / sigma_angle``
    (in the virtual image when ``R_vc`` is given, else in the image, with wider sigmas) and
    ``(area_px / quad area - 1) / sig_area`` (the area ratio, in the image) and
    ``(1 - fill) / 0.15`` (``fill``: :func:`corner_fill`); the sigmas of sides, angles and area
    grow as ``1 / mean side`` (corner errors of a fraction of a pixel).
    """
    if R_vc is not None:
        q = _virtual(corners, R_vc, cam)
        if q is None:
            return 0.0
        sig_size, sig_sides, sig_angle = 0.12, 0.05, 4.0
    else:
        q = corners
        sig_size, sig_sides, sig_angle = 0.3, 0.25, 15.0
    edges = np.roll(q, -1, axis=0) - q
    sides = np.hypot(edges[:, 0], edges[:, 1])
    if not np.all(sides > 0.5):
        return 0.0
    mean_side = float(sides.mean())
    # corner errors of ~0.3 px make the sides differ by ~1 px and the angles by ~80/L deg
    sig_sides = math.hypot(sig_sides, 1.2 / mean_side)
    sig_angle = math.hypot(sig_angle, 80.0 / mean_side)
    sig_area = math.hypot(0.1, 1.5 / mean_side)
    prev = np.roll(edges, 1, axis=0)
    cosang = -np.sum(prev * edges, axis=1) / (np.roll(sides, 1) * sides)
    angle_dev = float(np.max(np.abs(np.degrees(np.arccos(np.clip(cosang, -1, 1))) - 90.0)))
    quad_area = abs(_shoelace(corners[:, 0], corners[:, 1]))
    if quad_area <= 0.0:
        return 0.0
    x = np.array(
        [
            math.log(mean_side / expected_side_px) / sig_size,
            (sides.max() - sides.min()) / mean_side / sig_sides,
            angle_dev / sig_angle,
            (area_px / quad_area - 1.0) / sig_area,
            (1.0 - fill) / 0.15,
        ]
    )
    return float(np.exp(-0.5 * np.sum(x * x)))


def _order(corners: np.ndarray, previous: Detection | None) -> np.ndarray:
    """Cyclic order of the geometric camera (negative shoelace in (u, n)) and start vertex."""
    if _shoelace(corners[:, 0], corners[:, 1]) > 0:
        corners = corners[::-1]
    shifts = [np.roll(corners, -k, axis=0) for k in range(4)]
    if previous is not None and previous.detected and np.all(np.isfinite(previous.u)):
        prev = np.column_stack([previous.u, previous.n])
        k = int(np.argmin([np.sum((s - prev) ** 2) for s in shifts]))
    else:
        rel = corners - corners.mean(axis=0)
        k = int(np.argmax(rel[:, 0] - rel[:, 1]))
    return shifts[k]


# -- the detector ------------------------------------------------------------------------------


def _analyse(img, comp, r0, c0, side, contrast, band, R_vc, cam):
    """(confidence, corners (4, 2) in image pixels) of one component, or None.

    First a cheap test on the second moments of its pixels: a square's covariance is
    isotropic (eigenvalues L^2/12), and stays within a ratio of ~2.1 at 20 deg of tilt; an
    elongated component (ratio > MAX_ANISOTROPY = 3; a rectangle of aspect a has a^2) is not
    fitted.
    """
    all_r, all_c = np.nonzero(comp)
    cov = np.cov(np.vstack([all_c, all_r]).astype(float))
    lo, hi = np.linalg.eigvalsh(cov)
    if not lo > 0 or hi / lo > MAX_ANISOTROPY:
        return None
    h, w = img.shape
    margin = int(math.ceil(band)) + 2
    a0, a1 = max(r0 - margin, 0), min(r0 + comp.shape[0] + margin, h)
    b0, b1 = max(c0 - margin, 0), min(c0 + comp.shape[1] + margin, w)
    sub = img[a0:a1, b0:b1].astype(np.float64)
    inner = np.zeros_like(comp)
    inner[1:-1, 1:-1] = (
        comp[1:-1, 1:-1] & comp[:-2, 1:-1] & comp[2:, 1:-1] & comp[1:-1, :-2] & comp[1:-1, 2:]
    )
    rows, cols = np.nonzero(comp & ~inner)
    if len(rows) < 8:
        return None
    # boundary points and centroid in sub-image coordinates (pixel centres)
    off = np.array([c0 - b0, r0 - a0], dtype=float) + 0.5
    pts = np.column_stack([cols, rows]).astype(float) + off
    centre = np.array([all_c.mean(), all_r.mean()]) + off
    quad = initial_quad(pts, centre)
    if quad is None:
        return None
    corners = refine_corners(sub, quad, contrast < 0, band)
    if corners is None or not np.all(np.isfinite(corners)):
        return None
    # the refined corners must stay near the initial ones (else the fit diverged)
    if np.max(np.hypot(*(corners - quad).T)) > 0.35 * side + 2.0:
        return None
    inner_sub = np.zeros(sub.shape, dtype=bool)
    ir, ic = np.nonzero(inner)
    inner_sub[ir + r0 - a0, ic + c0 - b0] = True
    fill = corner_fill(sub, corners, inner_sub)
    corners = corners + np.array([b0, a0], dtype=float)
    return model_score(corners, len(all_r), side, R_vc, cam, fill), corners


def detect(
    image,
    expected_side_px: float,
    *,
    contrast: float = -70.0,
    intrinsics: CameraIntrinsics = DEFAULT_CAMERA,
    R_vc=None,
    previous: Detection | None = None,
    min_confidence: float = 0.1,
    edge_band: float = 2.0,
    full_search: bool = True,
) -> Detection:
    """Find the square target in ``image`` and its four vertices to sub-pixel accuracy.

    Parameters
    ----------
    image : ndarray of uint8, shape (height, width)
        ``img[n_index, u_index]`` (estimators.imaging.scene's convention).
    expected_side_px : float
        The target's side in the virtual (level) image, ``fu * 2 s / height`` with the
        camera's height above the target plane.
    contrast : float
        Expected target grey minus its surroundings (sign: dark < 0 < bright); the threshold is
        halfway, ``background + contrast / 2``.
    intrinsics : CameraIntrinsics
    R_vc : array_like (3, 3), optional
        Real-to-virtual camera rotation
        (``estimators.vision.equations.virtual_rotation(phi, theta)``):
        the shape is then matched in the virtual image (tight tolerances); without it, in the
        real image (for a camera close to level).
    previous : Detection, optional
        The last detection: search around it first, and start the cyclic order at the vertex
        closest to its first.
    min_confidence : float
        Below this confidence the best candidate is rejected.
    edge_band : float
        Half width [px] of the band of pixels each side's line is fitted to (grow it with blur,
        about 2 + 2.5 blur sigma).
    full_search : bool
        False: search only the region around ``previous`` (:func:`search_box`), never the
        whole image, and read no pixel outside that region plus ``edge_band + 3`` px (for an
        image rendered only there; the caller searches the whole image when this fails).

    Returns
    -------
    Detection; never raises for bad input (``detected = False`` and a reason).
    """
    try:
        return _detect(
            image,
            expected_side_px,
            contrast,
            intrinsics,
            R_vc,
            previous,
            min_confidence,
            edge_band,
            full_search,
        )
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


def _detect(
    image, side, contrast, cam, R_vc, previous, min_confidence, band, full_search=True
) -> Detection:
    img = np.asarray(image)
    if img.ndim != 2 or img.dtype != np.uint8 or min(img.shape) < 8:
        return _fail("image must be a 2-D uint8 array of at least 8 x 8 pixels")
    side = float(side)
    if not (math.isfinite(side) and side > 0.0):
        return _fail("expected_side_px is not a finite positive number")
    if not (math.isfinite(contrast) and contrast != 0.0):
        return _fail("contrast must be finite and non-zero")
    if R_vc is not None and not np.all(np.isfinite(np.asarray(R_vc, dtype=float))):
        return _fail("R_vc is not finite")
    if side < 4.0:
        return _fail(f"expected side {side:.1f} px is too small (< 4 px)")
    h, w = img.shape
    area_range = (0.3 * side**2, 3.5 * side**2)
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
        best = None
        truncated = False
        for comp, r0, c0, area, at_image, at_box in candidates(
            img, box, side, contrast, area_range
        ):
            if at_image:
                truncated = True
                continue
            if area < area_range[0]:
                continue
            if at_box and not full:
                continue
            result = _analyse(img, comp, r0, c0, side, contrast, band, R_vc, cam)
            if result is not None and (best is None or result[0] > best[0]):
                best = result
        if best is not None and best[0] >= accept:
            corners = _order(best[1], previous)
            return Detection(
                True,
                tuple(float(v) for v in corners[:, 0]),
                tuple(float(v) for v in corners[:, 1]),
                float(best[0]),
                "",
            )
        if best is not None:
            reason = f"no candidate matches the target model (best confidence {best[0]:.2f})"
        if truncated and (best is None or best[0] < min_confidence):
            reason = "a candidate touches the image border (target truncated?)"
    return _fail(reason)
