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
from .corners import NEXT, _as_list
from .fiducial import GRID, cell_centres, identify, ring_centres
from .lens import distort_pixels
from .projection import VERTEX_SIGNS

#: Smallest code cell [px] (the side over GRID) at which the code is read; below it the
#: detector falls back to the outline (and the temporal gate).
MIN_CELL_PX = 1.5
#: Largest uncertain share of the grey range at a code cell (else the reading is refused).
CELL_MARGIN = 0.15
#: Contrast [grey levels] above which the shape tolerances do not grow: below it the corners'
#: errors (and so the tolerances' pixel terms) grow as the image noise over the contrast.
REFERENCE_CONTRAST = 50.0
#: Mean spread of the sides' edge profiles [px] up to which an edge is sharp (an optical blur
#: of 1.5 px, a motion of 5 px across a side: 1.4 px); a dip of the ground's texture has
#: edges several pixels wide.
SHARP_SPREAD = 2.0
#: Mean edge spread of a sharp target's sides [px] (the pixel's ramp and the noise: 0.5 to
#: 0.8); beyond it the shape tolerances grow as the spread, at most MAX_SOFT times, for a
#: candidate whose contrast is at least SOFT_TEXTURE_SIGMAS spreads of the ground's texture.
SHARP_EDGE = 0.75
MAX_SOFT = 2.0
SOFT_TEXTURE_SIGMAS = 5.0
#: A candidate's contrast below this many spreads of the ground's texture (the depth of its
#: own dips, measured over the search region) is doubtful: a texture guard that scales with
#: the texture, one sigma of doubt per spread short of it.
TEXTURE_SIGMAS = 3.0
#: Elongation (square root of the levelled covariance's eigenvalue ratio, beyond the square's
#: allowance) that costs one sigma: a rectangle of aspect 1.3 of 8 px is two sigmas off.
ELONGATION_SIGMA = 0.06


def shoelace(u, n) -> float:
    """Signed area of a polygon of vertices ``(u, n)`` (positive counter-clockwise in a
    right-handed frame)."""
    u, n = np.asarray(u, dtype=float).tolist(), np.asarray(n, dtype=float).tolist()
    k = len(u)
    return 0.5 * sum(u[i] * n[(i + 1) % k] - u[(i + 1) % k] * n[i] for i in range(k))


def quad_shape(q):
    """``(sides, cosines, area)`` of a quadrilateral (a (4, 2) array or four (u, n)): side k
    from vertex k to k + 1, the cosine of the interior angle at each vertex, the signed
    (shoelace) area; plain Python floats (four vertices cost less in plain arithmetic than
    in numpy calls)."""
    pts = [(float(u), float(n)) for u, n in _as_list(q)]
    edges = [(pts[(k + 1) % 4][0] - pts[k][0], pts[(k + 1) % 4][1] - pts[k][1]) for k in range(4)]
    sides = [math.hypot(*e) for e in edges]
    cosines = []
    for k in range(4):
        (a, b), (c, d) = edges[k - 1], edges[k]
        den = sides[k - 1] * sides[k]
        cosines.append(-(a * c + b * d) / den if den > 0.0 else 1.0)
    area = 0.5 * sum(pts[k][0] * pts[(k + 1) % 4][1] - pts[(k + 1) % 4][0] * pts[k][1]
                     for k in range(4))  # fmt: skip
    return sides, cosines, area


def virtual(corners, R_vc, cam: CameraIntrinsics):
    """Virtual-camera pixels (k, 2) of ideal image points (k, 2) (eq 37), or None when a ray
    is not below the virtual camera."""
    R = R_vc.tolist() if isinstance(R_vc, np.ndarray) else [list(r) for r in R_vc]
    out = []
    for u, n in _as_list(corners):
        x, y = (float(u) - cam.u0) / cam.fu, (float(n) - cam.n0) / cam.fn
        m = [r[0] * x + r[1] * y + r[2] for r in R]
        if not m[2] > 1e-9:
            return None
        beta = 1.0 / m[2]  # (eq 37)
        out.append((cam.u0 + cam.fu * beta * m[0], cam.n0 + cam.fn * beta * m[1]))
    return np.array(out)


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
    pts = [(float(u), float(n)) for u, n in _as_list(corners)]
    cu, cn = sum(p[0] for p in pts) / 4.0, sum(p[1] for p in pts) / 4.0
    samples = []
    for k in range(4):  # corners, then side midpoints, each moved inside toward the centroid
        samples.append((pts[k], depth))
    for k in range(4):
        a, b = pts[k], pts[(k + 1) % 4]
        samples.append((((a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0), depth / math.sqrt(2.0)))
    u, n = [], []
    for (pu, pn), dist in samples:
        du, dn = cu - pu, cn - pn
        r = max(math.hypot(du, dn), 1e-9)
        u.append(pu + dist * du / r)
        n.append(pn + dist * dn / r)
    e = ((bilinear(sub, np.array(u), np.array(n)) - background) / (level - background)).tolist()
    mid = [min(max(v, 0.05), 1.0) for v in e[4:]]
    ratio = sum(e[k] / (mid[k - 1] * mid[k]) for k in range(4)) / 4.0
    return min(max(ratio, 0.0), 1.0)


def homography(src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """The 3x3 homography mapping four points ``src`` (4, 2) onto ``dst`` (4, 2) (DLT)."""
    rows = []
    for (x, y), (u, v) in zip(src, dst):
        rows.append([x, y, 1, 0, 0, 0, -u * x, -u * y, -u])
        rows.append([0, 0, 0, x, y, 1, -v * x, -v * y, -v])
    _, _, vt = np.linalg.svd(np.asarray(rows, dtype=float))
    return vt[-1].reshape(3, 3)


def read_code(img, corners, background: float, cam: CameraIntrinsics, lens: LensDistortion):
    """``((code_id, quarter_turns, distance) or None, dark)`` of the code read inside the
    quadrilateral ``corners`` (ideal pixels, any start, the projection's orientation): None
    when it cannot be read (cells under MIN_CELL_PX, or a cell within CELL_MARGIN of the
    threshold); ``dark`` the border's grey (NaN when the cells are under MIN_CELL_PX).

    The cells (estimators.imaging.fiducial; five points each, the centre and four a quarter
    of a cell away) are mapped by the homography of the square ``[-1, 1]^2`` onto the
    corners, then through the calibrated lens into the raw image; the dark reference is the
    median of the 16 border cells, the threshold halfway to the background.
    """
    sides = np.hypot(*(corners[NEXT] - corners).T)
    if sides.min() / GRID < MIN_CELL_PX:
        return None, math.nan
    H = homography(np.array(VERTEX_SIGNS, dtype=float), corners)
    centres = np.vstack([cell_centres(1.0), ring_centres(1.0)])
    # each cell's grey: the mean of five samples, its centre and four points a quarter of a
    # cell away (the noise averaged, the neighbouring cells' blur kept out)
    spots = np.array([(0.0, 0.0), (0.1, 0.0), (-0.1, 0.0), (0.0, 0.1), (0.0, -0.1)])
    pts = (centres[:, None, :] + spots[None, :, :]).reshape(-1, 2)
    p = np.column_stack([pts, np.ones(len(pts))]) @ H.T
    u, n = distort_pixels(p[:, 0] / p[:, 2], p[:, 1] / p[:, 2], cam, lens)
    grey = bilinear(img, u, n).reshape(len(centres), len(spots)).mean(axis=1)
    dark = float(np.sort(grey[9:])[7:9].mean())  # the median of the 16 border cells
    span = background - dark
    if not span > 0.0:
        return None, dark
    e = (grey[:9] - dark) / span
    if np.any(np.abs(e - 0.5) < CELL_MARGIN):
        return None, dark
    reading = int(sum(1 << k for k in range(9) if e[k] > 0.5))
    return identify(reading), dark


def area_scale(R_vc, cam: CameraIntrinsics, box) -> tuple[float, float]:
    """Smallest and largest image area of a unit area of the levelled image over ``box``
    (at its corners, edge midpoints and centre): the image-to-levelled map is the homography
    ``G = K R_vc K^-1`` (eq 37), whose local area scale at ``p`` is ``det G / (g3 . p)^3``
    (``g3`` its third row); the inverse for levelled to image. (1, 1) without ``R_vc``.
    ``det G = det R_vc = 1`` and ``g3 . p = r3 . K^-1 p`` (plain floats: nine points)."""
    if R_vc is None:
        return 1.0, 1.0
    r3 = np.asarray(R_vc, dtype=float)[2].tolist()
    r0, r1, c0, c1 = box
    scales = []
    for u in (c0, 0.5 * (c0 + c1), c1):
        for n in (r0, 0.5 * (r0 + r1), r1):
            w = r3[0] * (u - cam.u0) / cam.fu + r3[1] * (n - cam.n0) / cam.fn + r3[2]
            if not w > 1e-9:
                return 1e-3, 1e3
            scales.append(w**3)  # image area per levelled area
    return min(scales), max(scales)


def magnification(quad, levelled) -> float:
    """sqrt(levelled area / image area) of a quadrilateral: how much the levelling stretches
    its pixel errors."""
    a, b = abs(quad_shape(quad)[2]), abs(quad_shape(levelled)[2])
    return math.sqrt(b / a) if a > 0.0 and b > 0.0 else 1.0


def plausible(quad, filled: float, side: float, R_vc, cam) -> bool:
    """A cheap look at the first quadrilateral before the fit (most texture blobs end here):
    in the levelled image (without ``R_vc``: the image) sides within a ratio of 2 and of 0.5
    to 2 expected sides (the prior's error and the first quadrilateral's pixel error), no
    angle off by more than 35 deg; the filled area 0.6 to ``1.15 (1 + 1.5 / side)^2`` of the
    quadrilateral's (the first quadrilateral joins boundary pixel centres, about a pixel
    inside the sides; a disc's or a round blob's is inscribed, pi / 2 of it)."""
    q = quad if R_vc is None else virtual(quad, R_vc, cam)
    if q is None:
        return False
    sides, cosines, level_area = quad_shape(q)
    area = abs(quad_shape(quad)[2])
    if not area > 0.0 or min(sides) <= 0.0:
        return False
    # a pixel at each end of a short side, as the levelling stretches it
    slack = 2.0 * math.sqrt(abs(level_area) / area) / max(side, 1.0)
    if max(sides) / min(sides) > 2.0 + 4.0 * slack:
        return False
    mean = sum(sides) / 4.0
    if not (0.5 - slack) * side <= mean <= (2.0 + slack) * side:
        return False
    if max(abs(c) for c in cosines) > math.sin(math.radians(35.0)) + 2.0 * slack:
        return False
    return 0.6 <= filled / area <= 1.15 * (1.0 + 1.5 / math.sqrt(area)) ** 2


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
    terms: dict | None = None,
    contrast: float = REFERENCE_CONTRAST,
    edge_spread: float = 0.0,
    texture: float = 0.0,
    elongation: float = 0.0,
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
    ``terms``, when given, receives each ``x`` by name (a diagnosis of a rejection). The pixel
    terms of the sigmas and the fill's grow as ``REFERENCE_CONTRAST / contrast`` (at most 3x)
    for a target fainter than REFERENCE_CONTRAST (its measured contrast). The edges' sharpness:
    ``max(0, edge_spread - SHARP_SPREAD) / 0.5`` (the mean measured spread of the sides); the
    contrast against the texture, ``max(0, TEXTURE_SIGMAS texture - contrast) / texture``; the
    component's elongation beyond a square's (its levelled covariance, measured on all its
    pixels: steadier than the corners of a small target) over ELONGATION_SIGMA.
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
    sides, cosines, _ = quad_shape(q)
    if not min(sides) > 0.5:
        return 0.0
    mean_side = sum(sides) / 4.0
    image_side = mean_side / max(magnification, 1e-3)
    # corner errors of ~0.3 px make the sides differ by ~1 px and the angles by ~80/L deg
    # ... and as the noise over the contrast: a faint target's edges are noisier
    faint = min(max(1.0, REFERENCE_CONTRAST / max(abs(contrast), 1.0)), 2.5)
    # ... and as the edges' measured spread (a blurred corner is rounded over about its
    # spread), for a candidate that stands SOFT_TEXTURE_SIGMAS above the texture: a dip of the
    # texture is as soft, but shallow
    if abs(contrast) >= SOFT_TEXTURE_SIGMAS * max(texture, 1.0):
        faint *= min(max(1.0, edge_spread / SHARP_EDGE), MAX_SOFT)
    sig_sides = math.hypot(sig_sides, 1.2 * faint / image_side)
    sig_angle = math.hypot(sig_angle, 80.0 * faint / image_side)
    sig_area = math.hypot(0.1, 1.5 * faint / image_side)
    angle_dev = max(abs(math.degrees(math.acos(min(max(c, -1.0), 1.0))) - 90.0)
                    for c in cosines)  # fmt: skip
    quad_area = abs(quad_shape(corners)[2])
    if quad_area <= 0.0:
        return 0.0
    size_tol = math.log(1.0 + size_tolerance) if R_vc is not None else math.log(1.6)
    x = [
        max(0.0, abs(math.log(mean_side / expected_side_px)) - size_tol) / 0.08,
        (max(sides) - min(sides)) / mean_side / sig_sides,
        angle_dev / sig_angle,
        (area_px / quad_area - 1.0) / sig_area,
        (1.0 - fill) / (0.15 * faint),
        max(0.0, uniformity - 0.15) / 0.08,
        max(0.0, edge_spread - SHARP_SPREAD) / 0.5,
        max(0.0, TEXTURE_SIGMAS * texture - abs(contrast)) / max(texture, 1.0),
        elongation / ELONGATION_SIGMA,
    ]
    if terms is not None:
        terms.update(zip(("size", "sides", "angles", "area", "fill", "uniformity", "edges",
                          "texture", "elongation"), x))
    return math.exp(-0.5 * sum(v * v for v in x))
