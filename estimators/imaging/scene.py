"""Synthetic camera images of the ground plane: a pure numpy renderer (no FMI, numpy only).

This module holds the scene (:class:`Scene`, :class:`Decoy`, :func:`place_decoys`), the
objects' anti-aliased coverage, the blur and :func:`render`; the camera geometry is in
:mod:`estimators.imaging.projection` and the textured ground and noise tiles in
:mod:`estimators.imaging.ground` (both re-exported here).

Conventions (docs/contributing.md "Frames and shared interfaces", docs/rendering.md):

* inertial x, y horizontal, z up; the camera pose is ``(R_c, O_c)``: the columns of ``R_c``
  are the camera axes in the inertial frame, ``O_c`` the optical centre (the Camera's
  ``CameraModel.pose()``). A point ``P`` has camera coordinates ``cP = R_c^T (P - O_c)``
  (eq 31) and pixels ``u = fu X/Z + u0``, ``n = fn Y/Z + n0`` (eq 32-33), ``fu = kx f``,
  ``fn = ky f``;
* the image is ``img[row, col] = img[n_index, u_index]``, shape ``(height, width)``, uint8;
* **pixel centres**: pixel (col ``i``, row ``j``) covers ``u in [i, i+1)``, ``n in [j, j+1)``;
  its value is the scene seen through its centre ``(u, n) = (i + 0.5, j + 0.5)`` (the ground
  texture) or its area coverage (the edges of the target and of the decoys).

Model (docs/rendering.md):

* **ground** z = 0: the ray through a pixel centre, ``d = R_c K^-1 (u, n, 1)``, meets the
  ground at ``G = O_c - (O_c,z / d_z) d`` when ``d_z < 0``; both ground coordinates are ratios
  of linear functions of ``(u, n)`` (the image-to-ground homography), evaluated for the whole
  image by broadcasting a row and a column. They index a periodic tile of smoothed value
  noise (seeded, nearest texel of ``texel`` metres). Other pixels (above the horizon, or the
  camera not above the ground) get the constant ``sky`` value;
* **target**: the square of half side ``half_size`` in the plane z = zt, vertices in paper
  order ``(+s,+s), (-s,+s), (-s,-s), (+s,-s)`` rotated by ``psit``; a uniform grey
  ``ground_mean + contrast``;
* **decoys** (:class:`Decoy`): rectangles and discs on the ground, seeded placement
  (:func:`place_decoys`);
* **anti-aliasing**: a ground line ``l . (x, y, 1) = 0`` maps to the image line
  ``l_i = H^-T l`` (``H`` the plane-to-image homography), and ``l_i . (u, n, 1) / |l_i[:2]|`` is
  the signed distance in pixels, exact since lines map to lines. The coverage of a polygon is
  the product over its edges of ``clip(0.5 + d, 0, 1)`` (a one-pixel ramp: the exact area of a
  pixel cut by one straight edge parallel to an axis, symmetric about the edge in general, so
  edge positions are unbiased). A disc's image is a conic ``Q``; its signed distance is
  ``-Q / |grad Q|`` to first order;
* optional **blur**: a separable Gaussian of standard deviation ``blur`` pixels (the optics),
  then **noise**: additive Gaussian of standard deviation ``noise`` grey levels (the sensor),
  then rounding and clipping to 0..255.

Reproducibility: :func:`render` is a pure function of its arguments; every random quantity
comes from ``numpy.random.default_rng`` seeded with ``Scene.seed`` (texture, noise tile) and
``(Scene.seed, frame_index)`` (the per-frame noise window). The noise is a window of a
precomputed, seeded tile of Gaussian noise at a per-frame random offset and flip (drawing
307 200 normals costs ~3 ms; the window costs one pass): each frame's noise is white
Gaussian, but two frames' noise fields are shifted copies of each other.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..geometry import TARGET_HALF_SIDE
from ..vision.equations import CameraIntrinsics
from .ground import TILE, frame_noise, ground_image, texture_tile
from .projection import (
    DEFAULT_CAMERA,
    H_MIN,
    VERTEX_SIGNS,
    camera_pose,
    intrinsic_matrix,
    plane_homography,
    project_points,
    random_view,
    target_vertices,
    valid_pose,
)

#: Re-exported: the scene's geometry lives in estimators.imaging.projection, the ground in
#: estimators.imaging.ground (this module's API stays ``from estimators.imaging.scene import ...``).
__all__ = [
    "DEFAULT_CAMERA", "H_MIN", "TILE", "VERTEX_SIGNS", "Decoy", "Scene", "camera_pose",
    "gaussian_blur", "intrinsic_matrix", "place_decoys", "plane_homography", "project_points",
    "random_view", "render", "target_vertices", "texture_tile",
]  # fmt: skip


@dataclass(frozen=True)
class Decoy:
    """An object on the ground that is not the target.

    ``kind`` is ``"rect"`` (half sides ``half_x``, ``half_y`` along its axes, rotated by
    ``psi`` about z) or ``"disc"`` (radius ``half_x``); centre ``(x, y)`` on z = 0; grey
    ``ground_mean + contrast``.
    """

    kind: str
    x: float
    y: float
    psi: float = 0.0
    half_x: float = TARGET_HALF_SIDE  # [m] by default, the target's size
    half_y: float = TARGET_HALF_SIDE
    contrast: float = -70.0


@dataclass(frozen=True)
class Scene:
    """Parameters of the rendered scene (all but ``decoys`` are scalars; hashable).

    seed : int
        Seeds the ground texture and the pixel noise.
    half_size : float
        Half side of the square target [m] (the Camera's ``half_size``).
    contrast : float
        Target grey minus ``ground_mean`` [grey levels]; negative: a dark target.
    ground_mean, texture_std : float
        Mean and standard deviation of the ground texture [grey levels].
    texel : float
        Size of one texture texel on the ground [m]; the tile repeats every TILE texels.
    noise : float
        Standard deviation of the additive pixel noise [grey levels], 0 = none.
    blur : float
        Standard deviation of the Gaussian blur [px], 0 = none.
    sky : int
        Grey of the pixels that do not see the ground.
    decoys : tuple of Decoy
        Other objects on the ground (see :func:`place_decoys`).
    """

    seed: int = 0
    half_size: float = TARGET_HALF_SIDE
    contrast: float = -70.0
    ground_mean: float = 140.0
    texture_std: float = 12.0
    texel: float = 0.025
    noise: float = 2.0
    blur: float = 0.0
    sky: int = 220
    decoys: tuple[Decoy, ...] = ()


# -- shapes ------------------------------------------------------------------------------------


def _polygon_lines(vertices_xy) -> np.ndarray:
    """Ground lines (k, 3) of a convex polygon's edges, positive inside: ``l . (x, y, 1)``."""
    v = np.asarray(vertices_xy, dtype=float)
    w = v[np.r_[1 : len(v), 0]]  # the next vertex
    orient = 1.0 if np.sum(v[:, 0] * w[:, 1] - w[:, 0] * v[:, 1]) > 0 else -1.0
    nx, ny = -(w[:, 1] - v[:, 1]) * orient, (w[:, 0] - v[:, 0]) * orient  # inward normals
    return np.column_stack([nx, ny, -(nx * v[:, 0] + ny * v[:, 1])])


def _bbox(H, points_xy, margin: float, height: int, width: int):
    """Pixel bounding box (r0, r1, c0, c1) of ground points' images, or the whole image when
    one is not in front of the camera; None when it is empty."""
    p = np.asarray(points_xy) @ H[:, :2].T + H[:, 2]
    if np.all(p[:, 2] > 0.0):
        u, n = p[:, 0] / p[:, 2], p[:, 1] / p[:, 2]
        c0 = max(int(math.floor(u.min() - margin)), 0)
        c1 = min(int(math.ceil(u.max() + margin)), width)
        r0 = max(int(math.floor(n.min() - margin)), 0)
        r1 = min(int(math.ceil(n.max() + margin)), height)
    else:
        r0, r1, c0, c1 = 0, height, 0, width
    if r1 <= r0 or c1 <= c0:
        return None
    return r0, r1, c0, c1


def _polygon_coverage(Hinv, lines, box) -> np.ndarray:
    """Area coverage of a convex ground polygon on the pixels of ``box``.

    Image lines ``l_i = H^-T l`` (sign kept for points in front), signed distance
    ``d = l_i . (u, n, 1) / |l_i[:2]|`` at the pixel centres, coverage ``prod clip(0.5 + d)``.
    """
    r0, r1, c0, c1 = box
    u = np.arange(c0, c1, dtype=float) + 0.5
    n = (np.arange(r0, r1, dtype=float) + 0.5)[:, None]
    image_lines = lines @ Hinv  # rows: (H^-T l)^T = l^T H^-1
    image_lines /= np.hypot(image_lines[:, 0], image_lines[:, 1])[:, None]
    cov = None
    for a, b, c in image_lines:
        ramp = np.clip((a * u + 0.5) + (b * n + c), 0.0, 1.0)
        cov = ramp if cov is None else np.multiply(cov, ramp, out=cov)
    return cov


def _disc_coverage(Hinv, centre, radius: float, box) -> np.ndarray:
    """Area coverage of a ground disc: ``Q = p^T C p`` with ``C = H^-T C_g H^-1`` (the conic
    image), signed distance ``-Q / |grad Q|`` (first order), ramp ``clip(0.5 + d)``."""
    r0, r1, c0, c1 = box
    cx, cy = centre
    Cg = np.array([[1.0, 0.0, -cx], [0.0, 1.0, -cy], [-cx, -cy, cx * cx + cy * cy - radius**2]])
    C = Hinv.T @ Cg @ Hinv
    u = np.arange(c0, c1, dtype=float) + 0.5
    n = (np.arange(r0, r1, dtype=float) + 0.5)[:, None]
    gu = C[0, 0] * u + C[0, 1] * n + C[0, 2]
    gn = C[1, 0] * u + C[1, 1] * n + C[1, 2]
    q = gu * u + gn * n + (C[2, 0] * u + C[2, 1] * n + C[2, 2])
    with np.errstate(all="ignore"):
        d = -q / (2.0 * np.hypot(gu, gn))
    return np.clip(0.5 + np.nan_to_num(d, nan=-1.0), 0.0, 1.0)


def _clip(box, window):
    """The intersection of two pixel boxes ``(r0, r1, c0, c1)``, or None when it is empty
    (or ``box`` is None)."""
    if box is None:
        return None
    r0, r1 = max(int(box[0]), window[0]), min(int(box[1]), window[1])
    c0, c1 = max(int(box[2]), window[2]), min(int(box[3]), window[3])
    return (r0, r1, c0, c1) if r1 > r0 and c1 > c0 else None


def _shapes(scene: Scene, target_pose):
    """(z_plane, grey, kind, geometry) of every object: decoys first, then the target."""
    out = []
    for d in scene.decoys:
        grey = scene.ground_mean + d.contrast
        if d.kind == "disc":
            out.append((0.0, grey, "disc", ((d.x, d.y), d.half_x)))
        else:
            c, s = math.cos(d.psi), math.sin(d.psi)
            v = [
                (
                    d.x + d.half_x * sx * c - d.half_y * sy * s,
                    d.y + d.half_x * sx * s + d.half_y * sy * c,
                )
                for sx, sy in VERTEX_SIGNS
            ]
            out.append((0.0, grey, "poly", np.array(v)))
    vt = target_vertices(target_pose, scene.half_size)
    out.append((float(vt[0, 2]), scene.ground_mean + scene.contrast, "poly", vt[:, :2]))
    return out


# -- blur and the renderer ---------------------------------------------------------------------


def gaussian_blur(img_f: np.ndarray, sigma: float) -> np.ndarray:
    """Separable Gaussian blur (std ``sigma`` px, kernel radius ceil(3 sigma), edges
    replicated): a weighted sum of shifted slices along each axis."""
    radius = max(1, int(math.ceil(3.0 * sigma)))
    x = np.arange(-radius, radius + 1, dtype=float)
    w = np.exp(-0.5 * (x / sigma) ** 2)
    w /= w.sum()
    for axis in (0, 1):
        pad = [(0, 0), (0, 0)]
        pad[axis] = (radius, radius)
        p = np.pad(img_f, pad, mode="edge")
        size = img_f.shape[axis]
        out = np.zeros_like(img_f)
        for k, wk in enumerate(w):
            sl = [slice(None), slice(None)]
            sl[axis] = slice(k, k + size)
            out += np.float32(wk) * p[tuple(sl)]
        img_f = out
    return img_f


def render(
    scene: Scene,
    R_c,
    O_c,
    target_pose,
    intrinsics: CameraIntrinsics = DEFAULT_CAMERA,
    frame_index: int = 0,
    window=None,
) -> np.ndarray:
    """The camera's grey image of the ground, the target and the decoys.

    Parameters
    ----------
    scene : Scene
    R_c : array_like (3, 3)
        Camera axes (columns) in the inertial frame (``CameraModel.pose()[0]``).
    O_c : array_like (3,)
        Camera origin in the inertial frame [m] (``CameraModel.pose()[1]``).
    target_pose : (xt, yt, zt, psit)
        Target centre [m] and heading [rad].
    intrinsics : CameraIntrinsics
        ``f, kx, ky, u0, n0, width, height`` (eq 32-33).
    frame_index : int
        Selects this frame's pixel noise.
    window : (r0, r1, c0, c1), optional
        Render only these rows and columns, each pixel the value it has in the whole image;
        the other pixels are ``sky``. Ignored with blur (which mixes neighbouring pixels).

    Returns
    -------
    ndarray of uint8, shape (height, width): ``img[n_index, u_index]``. A non-finite pose or
    a camera not above the ground gives a uniform ``sky`` image (no exception).
    """
    height, width = int(intrinsics.height), int(intrinsics.width)
    if not valid_pose(R_c, O_c) or not np.all(np.isfinite(np.asarray(target_pose, float))):
        return np.full((height, width), scene.sky, dtype=np.uint8)
    O_c = np.asarray(O_c, dtype=float)
    whole = (0, height, 0, width)
    w = whole if window is None or scene.blur > 0.0 else _clip(window, whole)
    if w is None:
        return np.full((height, width), scene.sky, dtype=np.uint8)
    wr0, wr1, wc0, wc1 = w
    if O_c[2] <= H_MIN:
        img = np.full((wr1 - wr0, wc1 - wc0), scene.sky, dtype=np.uint8)
        ground = None
    else:
        img, ground = ground_image(scene, R_c, O_c, intrinsics, height, width, w)
    shapes = _shapes(scene, target_pose) if O_c[2] > H_MIN else []
    img_f = img.astype(np.float32) if scene.blur > 0.0 else None
    planes = {}  # z -> (H, H^-1): the decoys share the ground's
    for z_plane, grey, kind, geom in shapes:
        if O_c[2] - z_plane <= H_MIN:
            continue
        if z_plane not in planes:
            H = plane_homography(R_c, O_c, z_plane, intrinsics)
            planes[z_plane] = (H, np.linalg.inv(H))
        H, Hinv = planes[z_plane]
        if kind == "disc":
            (cx, cy), r = geom
            square = np.array([(cx + r * sx, cy + r * sy) for sx, sy in VERTEX_SIGNS])
            box = _clip(_bbox(H, square, 2.0, height, width), w)
            if box is None:
                continue
            cov = _disc_coverage(Hinv, (cx, cy), r, box)
        else:
            box = _clip(_bbox(H, geom, 2.0, height, width), w)
            if box is None:
                continue
            cov = _polygon_coverage(Hinv, _polygon_lines(geom), box)
        r0, r1, c0, c1 = box[0] - wr0, box[1] - wr0, box[2] - wc0, box[3] - wc0
        if ground is not None:
            cov = cov * ground[r0:r1, c0:c1]
        # blend: grey + coverage (object - grey), in float over the bounding box only
        if img_f is not None:
            region = img_f[r0:r1, c0:c1]
            region += cov * (grey - region)
        else:
            region = img[r0:r1, c0:c1].astype(np.float32)
            region += cov * (grey - region)
            img[r0:r1, c0:c1] = np.clip(np.rint(region), 0, 255).astype(np.uint8)
    if img_f is not None:
        img = np.clip(np.rint(gaussian_blur(img_f, float(scene.blur))), 0, 255).astype(np.uint8)
    if scene.noise > 0.0:
        noisy = img.astype(np.int16)
        noisy += frame_noise(scene, frame_index, height, width)[wr0:wr1, wc0:wc1]
        img = np.clip(noisy, 0, 255, out=noisy).astype(np.uint8)
    if w != whole:
        full = np.full((height, width), scene.sky, dtype=np.uint8)
        full[wr0:wr1, wc0:wc1] = img
        img = full
    return img


# -- decoys ------------------------------------------------------------------------------------


def place_decoys(
    seed: int,
    centre=(0.0, 0.0),
    count: int = 4,
    ring=(1.2, 3.0),
    keep_out=(),
    clearance: float = 0.9,
    half_size: float = TARGET_HALF_SIDE,
    contrast: float = -70.0,
) -> tuple[Decoy, ...]:
    """Decoys around ``centre``, by a seeded rule: kinds in turn ``rect`` (aspect 2 to 3),
    large square (1.8 to 2.5 target sides), disc (radius 0.9 to 1.2 half sides), small square
    (0.4 to 0.55 sides); random heading; centre at a random angle and a distance in ``ring``
    [m] from ``centre``, redrawn (up to 50 times) while it is closer than ``clearance`` [m] to
    a point of ``keep_out`` (e.g. samples of the target's path) or to another decoy.
    """
    rng = np.random.default_rng([int(seed), 4])
    keep = [tuple(p) for p in keep_out]
    out: list[Decoy] = []
    for k in range(count):
        kind = k % 4
        for _ in range(50):
            a = rng.uniform(0.0, 2.0 * math.pi)
            r = rng.uniform(*ring)
            x, y = centre[0] + r * math.cos(a), centre[1] + r * math.sin(a)
            near = [(p[0], p[1]) for p in keep] + [(d.x, d.y) for d in out]
            if all(math.hypot(x - px, y - py) >= clearance for px, py in near):
                break
        psi = rng.uniform(0.0, math.pi)
        if kind == 0:
            hx = half_size * rng.uniform(1.4, 1.8)
            hy = hx / rng.uniform(2.0, 3.0)
            out.append(Decoy("rect", x, y, psi, hx, hy, contrast))
        elif kind == 1:
            h = half_size * rng.uniform(1.8, 2.5)
            out.append(Decoy("rect", x, y, psi, h, h, contrast))
        elif kind == 2:
            out.append(Decoy("disc", x, y, 0.0, half_size * rng.uniform(0.9, 1.2), 0.0, contrast))
        else:
            h = half_size * rng.uniform(0.4, 0.55)
            out.append(Decoy("rect", x, y, psi, h, h, contrast))
    return tuple(out)
