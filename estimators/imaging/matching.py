"""Model matching of a candidate quadrilateral (numpy only): the levelled image (eq 37), the
shape and size score, the corner fill, the interior's grey level and the code reading
(step 5 of :func:`estimators.imaging.detector.detect`; docs/rendering.md "Detector").

Corners are ideal pinhole pixels (the calibrated lens removed); the image is sampled at their
raw (distorted) positions.
"""

from __future__ import annotations

import math

import numpy as np

from ..parameters import CameraIntrinsics, LensDistortion
from .fiducial import GRID, cell_centres, identify, ring_centres
from .lens import distort_pixels
from .projection import VERTEX_SIGNS

#: Smallest code cell [px] (the side over GRID) at which the code is read; below it the
#: detector falls back to the outline (and the temporal gate).
MIN_CELL_PX = 1.5
#: Largest uncertain share of the grey range at a code cell (else the reading is refused).
CELL_MARGIN = 0.15


def shoelace(u, n) -> float:
    return 0.5 * float(np.sum(u * np.roll(n, -1) - np.roll(u, -1) * n))


def virtual(corners: np.ndarray, R_vc, cam: CameraIntrinsics):
    """Virtual-camera pixels of ideal image points (eq 37), or None when a ray is not below."""
    rays = np.column_stack(
        [(corners[:, 0] - cam.u0) / cam.fu, (corners[:, 1] - cam.n0) / cam.fn,
         np.ones(len(corners))]
    )  # fmt: skip
    mv = rays @ np.asarray(R_vc, dtype=float).T
    if not np.all(mv[:, 2] > 1e-9):
        return None
    beta = 1.0 / mv[:, 2]  # (eq 37)
    return np.column_stack([cam.u0 + cam.fu * beta * mv[:, 0], cam.n0 + cam.fn * beta * mv[:, 1]])


def bilinear(img: np.ndarray, u: np.ndarray, n: np.ndarray) -> np.ndarray:
    """Bilinear samples of ``img`` at continuous (u, n) (pixel centres at +0.5), clamped."""
    x = np.clip(np.asarray(u, float) - 0.5, 0.0, img.shape[1] - 1.001)
    y = np.clip(np.asarray(n, float) - 0.5, 0.0, img.shape[0] - 1.001)
    i, j = y.astype(int), x.astype(int)
    fy, fx = y - i, x - j
    top = img[i, j] * (1 - fx) + img[i, j + 1] * fx
    bottom = img[i + 1, j] * (1 - fx) + img[i + 1, j + 1] * fx
    return top * (1 - fy) + bottom * fy


def corner_fill(sub, corners, level: float, background: float, depth: float = 1.2):
    """How filled the four corners are, in [0, 1]: 1 for a square, near 0 for the
    quadrilateral fitted around a disc (its corners lie outside the disc).

    Grey levels are mapped to ``e = (grey - background) / (level - background)``. At each
    corner, ``c_k = e`` at ``depth`` px inside along the direction to the centroid; at each
    side's midpoint, ``m_k = e`` at ``depth / sqrt(2)`` px inside (the corner point's distance
    to both sides). A sharp or blurred corner of two straight edges has ``c_k ~ m_{k-1} m_k``
    (the product of the two edge profiles), so the result is ``mean(c_k / (m_{k-1} m_k))``,
    clipped: independent of the blur.
    """
    if abs(level - background) < 1e-6:
        return 0.0
    centre = corners.mean(axis=0)
    d = centre - corners
    d /= np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-9)[:, None]
    mid = 0.5 * (corners + np.roll(corners, -1, axis=0))  # midpoint of side k (k -> k+1)
    m = centre - mid
    m /= np.maximum(np.hypot(m[:, 0], m[:, 1]), 1e-9)[:, None]
    p = np.vstack([corners + depth * d, mid + (depth / math.sqrt(2.0)) * m])
    e = (bilinear(sub, p[:, 0], p[:, 1]) - background) / (level - background)
    c, side = e[:4], np.clip(e[4:], 0.05, 1.0)
    return float(np.clip(np.mean(c / (np.roll(side, 1) * side)), 0.0, 1.0))


def homography(src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """The 3x3 homography mapping four points ``src`` (4, 2) onto ``dst`` (4, 2) (DLT)."""
    rows = []
    for (x, y), (u, v) in zip(src, dst):
        rows.append([x, y, 1, 0, 0, 0, -u * x, -u * y, -u])
        rows.append([0, 0, 0, x, y, 1, -v * x, -v * y, -v])
    _, _, vt = np.linalg.svd(np.asarray(rows, dtype=float))
    return vt[-1].reshape(3, 3)


def read_code(img, corners, background: float, cam: CameraIntrinsics, lens: LensDistortion):
    """``(code_id, quarter_turns, distance)`` of the code read inside the quadrilateral
    ``corners`` (ideal pixels, any start, the projection's orientation), or None when it
    cannot be read: cells under MIN_CELL_PX, or a cell within CELL_MARGIN of the threshold.

    The cell centres (estimators.imaging.fiducial) are mapped by the homography of the unit
    square onto the corners, then through the calibrated lens into the raw image; the dark
    reference is the median of the 16 border cells, the threshold halfway to the background.
    """
    sides = np.hypot(*(np.roll(corners, -1, axis=0) - corners).T)
    if sides.min() / GRID < MIN_CELL_PX:
        return None
    H = homography(np.array(VERTEX_SIGNS, dtype=float), corners)
    pts = np.vstack([cell_centres(1.0), ring_centres(1.0)])
    p = np.column_stack([pts, np.ones(len(pts))]) @ H.T
    u, n = distort_pixels(p[:, 0] / p[:, 2], p[:, 1] / p[:, 2], cam, lens)
    grey = bilinear(img, u, n)
    dark = float(np.median(grey[9:]))
    span = background - dark
    if not span > 0.0:
        return None
    e = (grey[:9] - dark) / span
    if np.any(np.abs(e - 0.5) < CELL_MARGIN):
        return None
    reading = int(sum(1 << k for k in range(9) if e[k] > 0.5))
    return identify(reading)


def area_scale(R_vc, cam: CameraIntrinsics, box) -> tuple[float, float]:
    """Smallest and largest image area of a unit area of the levelled image over ``box``
    (at its corners, edge midpoints and centre): the image-to-levelled map is the homography
    ``G = K R_vc K^-1`` (eq 37), whose local area scale at ``p`` is ``det G / (g3 . p)^3``
    (``g3`` its third row); the inverse for levelled to image. (1, 1) without ``R_vc``."""
    if R_vc is None:
        return 1.0, 1.0
    K = np.array([[cam.fu, 0.0, cam.u0], [0.0, cam.fn, cam.n0], [0.0, 0.0, 1.0]])
    G = K @ np.asarray(R_vc, dtype=float) @ np.linalg.inv(K)
    r0, r1, c0, c1 = box
    us, ns = (c0, 0.5 * (c0 + c1), c1), (r0, 0.5 * (r0 + r1), r1)
    pts = np.array([(u, n, 1.0) for u in us for n in ns])
    w = pts @ G[2]
    if not np.all(w > 1e-9):
        return 1e-3, 1e3
    scale = np.abs(w**3 / np.linalg.det(G))  # image area per levelled area
    return float(scale.min()), float(scale.max())


def magnification(quad: np.ndarray, levelled: np.ndarray) -> float:
    """sqrt(levelled area / image area) of a quadrilateral: how much the levelling stretches
    its pixel errors."""
    a = abs(shoelace(quad[:, 0], quad[:, 1]))
    b = abs(shoelace(levelled[:, 0], levelled[:, 1]))
    return math.sqrt(b / a) if a > 0.0 and b > 0.0 else 1.0


def plausible(quad: np.ndarray, filled: float, side: float, R_vc, cam) -> bool:
    """A cheap look at the first quadrilateral before the fit (most texture blobs end here):
    in the levelled image (without ``R_vc``: the image) sides within a ratio of 2 and of 0.5
    to 2 expected sides (the prior's error and the first quadrilateral's pixel error), no
    angle off by more than 35 deg; the filled area 0.6 to ``1.15 (1 + 1.5 / side)^2`` of the
    quadrilateral's (the first quadrilateral joins boundary pixel centres, about a pixel
    inside the sides; a disc's or a round blob's is inscribed, pi / 2 of it)."""
    q = quad if R_vc is None else virtual(quad, R_vc, cam)
    if q is None:
        return False
    edges = np.roll(q, -1, axis=0) - q
    sides = np.hypot(edges[:, 0], edges[:, 1])
    # a pixel at each end of a short side, as the levelling stretches it
    slack = 2.0 * magnification(quad, q) / max(side, 1.0)
    if sides.min() <= 0.0 or sides.max() / sides.min() > 2.0 + 4.0 * slack:
        return False
    mean = float(sides.mean())
    if not (0.5 - slack) * side <= mean <= (2.0 + slack) * side:
        return False
    cosang = -np.sum(np.roll(edges, 1, axis=0) * edges, axis=1) / (np.roll(sides, 1) * sides)
    if np.max(np.abs(cosang)) > math.sin(math.radians(35.0)) + 2.0 * slack:
        return False
    area = abs(shoelace(quad[:, 0], quad[:, 1]))
    image_side = math.sqrt(area) if area > 0.0 else 1.0
    return area > 0.0 and 0.6 <= filled / area <= 1.15 * (1.0 + 1.5 / image_side) ** 2


def model_score(
    corners: np.ndarray,
    area_px: float,
    expected_side_px: float,
    R_vc=None,
    cam: CameraIntrinsics | None = None,
    fill: float = 1.0,
    size_tolerance: float = 0.3,
    uniformity: float = 0.0,
    magnification: float = 1.0,
) -> float:
    """Confidence in [0, 1] that the quadrilateral ``corners`` (4, 2; ideal pixels) is the
    target.

    Product of ``exp(-x^2 / 2)`` over: the size, ``max(0, |ln(mean side / expected)| -
    ln(1 + size_tolerance)) / 0.08`` (flat within the prior's tolerance: an altimeter 20 %
    off still passes); the equal sides ``(max - min) / mean / sigma_sides``; the right angles
    ``max |angle - 90 deg| / sigma_angle`` (sides and angles in the levelled image when
    ``R_vc`` is given, where the target is a square whatever the tilt; else in the image,
    wider); the area ``(area_px / quad area - 1) / sigma_area`` (in the image: a ratio that
    the tilt keeps); the corner fill ``(1 - fill) / 0.15`` (:func:`corner_fill`); the
    interior's grey spread ``max(0, uniformity - 0.15) / 0.08`` (its robust standard deviation
    over the contrast: a uniform target against textured ground). The sigmas of sides, angles
    and area grow as ``1 / mean side`` (corner errors of a fraction of a pixel), the side in
    the image: the levelled side over ``magnification`` (how much the levelling stretches).
    """
    cam = cam if cam is not None else CameraIntrinsics()
    if R_vc is not None:
        q = virtual(corners, R_vc, cam)
        if q is None:
            return 0.0
        sig_sides, sig_angle = 0.05, 4.0
    else:
        q = corners
        sig_sides, sig_angle = 0.25, 15.0
    edges = np.roll(q, -1, axis=0) - q
    sides = np.hypot(edges[:, 0], edges[:, 1])
    if not np.all(sides > 0.5):
        return 0.0
    mean_side = float(sides.mean())
    image_side = mean_side / max(magnification, 1e-3)
    # corner errors of ~0.3 px make the sides differ by ~1 px and the angles by ~80/L deg
    sig_sides = math.hypot(sig_sides, 1.2 / image_side)
    sig_angle = math.hypot(sig_angle, 80.0 / image_side)
    sig_area = math.hypot(0.1, 1.5 / image_side)
    prev = np.roll(edges, 1, axis=0)
    cosang = -np.sum(prev * edges, axis=1) / (np.roll(sides, 1) * sides)
    angle_dev = float(np.max(np.abs(np.degrees(np.arccos(np.clip(cosang, -1, 1))) - 90.0)))
    quad_area = abs(shoelace(corners[:, 0], corners[:, 1]))
    if quad_area <= 0.0:
        return 0.0
    size_tol = math.log(1.0 + size_tolerance) if R_vc is not None else math.log(1.6)
    x = np.array(
        [
            max(0.0, abs(math.log(mean_side / expected_side_px)) - size_tol) / 0.08,
            (sides.max() - sides.min()) / mean_side / sig_sides,
            angle_dev / sig_angle,
            (area_px / quad_area - 1.0) / sig_area,
            (1.0 - fill) / 0.15,
            max(0.0, uniformity - 0.15) / 0.08,
        ]
    )
    return float(np.exp(-0.5 * np.sum(x * x)))
