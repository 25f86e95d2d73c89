"""Synthetic camera images of the ground plane: a pure numpy renderer (no FMI, numpy only).

This module holds the scene (:class:`Scene`, its bounds :func:`check_scene`) and
:func:`render`; the camera geometry is :mod:`estimators.imaging.projection`, the lens
:mod:`estimators.imaging.lens`, the textured ground and the noise tile
:mod:`estimators.imaging.ground`, the anti-aliased shapes :mod:`estimators.imaging.coverage`,
the decoys and clutter :mod:`estimators.imaging.decoys`, the coded target
:mod:`estimators.imaging.fiducial`, light, blur and impulses :mod:`estimators.imaging.effects`
(the names used by callers are re-exported here).

Conventions (docs/contributing.md "Frames and shared interfaces", docs/rendering.md):

* inertial x, y horizontal, z up; the camera pose is ``(R_c, O_c)``: the columns of ``R_c``
  are the camera axes in the inertial frame, ``O_c`` the optical centre (the Camera's
  ``CameraModel.pose()``). A point ``P`` has camera coordinates ``cP = R_c^T (P - O_c)``
  (eq 31) and ideal pixels ``u = fu X/Z + u0``, ``n = fn Y/Z + n0`` (eq 32-33); through a
  lens (``distortion``) the raw pixel is the Brown-Conrady image of the ideal one;
* the image is ``img[row, col] = img[n_index, u_index]``, shape ``(height, width)``, uint8;
* **pixel centres**: pixel (col ``i``, row ``j``) covers ``u in [i, i+1)``, ``n in [j, j+1)``;
  its value is the scene seen through its centre ``(u, n) = (i + 0.5, j + 0.5)`` (the ground
  texture) or its area coverage (the edges of the target, the decoys and the shadow).

Image formation, in order: the ground (z = 0, a periodic texture through the image-to-ground
homography; the constant ``sky`` where a ray does not meet it); the decoys and the target
painted over it with anti-aliased coverage, the target a uniform ``ground_mean + contrast``
(or, with ``code_id >= 0``, the coded target: light cells of grey ``ground_mean +
code_light`` inside its dark border); the illumination (a linear gradient across the image,
a hard shadow on the ground); the optics' Gaussian blur and the exposure's motion blur; the
sensor's additive Gaussian noise, rounding, clipping and salt-and-pepper pixels.

Reproducibility: :func:`render` is a pure function of its arguments; every random quantity
comes from ``numpy.random.default_rng`` seeded with ``Scene.seed`` (texture, noise and impulse
tiles) and ``(Scene.seed, frame_index)`` (the per-frame windows of the tiles).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..geometry import TARGET_HALF_SIDE
from ..parameters import MAX_IMAGE_SIDE, CameraIntrinsics, LensDistortion
from .coverage import (
    bbox,
    box_coords,
    clip_box,
    ellipse_coverage,
    polygon_coverage,
    polygon_lines,
)
from .decoys import MAX_OBJECTS, Decoy, place_clutter, place_decoys, place_twins
from .effects import gaussian_blur, light_gain, motion_blur, salt_and_pepper, shadow_gain
from .fiducial import FAMILY, light_cells
from .ground import TILE, add_noise, ground_image, texture_tile
from .lens import NO_DISTORTION, ideal_map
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

#: Re-exported: callers keep ``from estimators.imaging.scene import ...``.
__all__ = [
    "DEFAULT_CAMERA", "H_MIN", "MAX_OBJECTS", "TILE", "VERTEX_SIGNS", "Decoy", "Scene",
    "camera_pose", "check_scene", "gaussian_blur", "intrinsic_matrix", "place_clutter",
    "place_decoys", "place_twins", "plane_homography", "project_points", "random_view",
    "render", "target_vertices", "texture_tile",
]  # fmt: skip

#: Largest optical blur [px] and exposure motion [px] a scene may ask for (their kernels'
#: sizes grow with them); the largest image side is the Camera's parameter's (MAX_IMAGE_SIDE).
MAX_BLUR = 5.0
MAX_MOTION = 40.0


@dataclass(frozen=True)
class Scene:
    """Parameters of the rendered scene (all but ``decoys`` are scalars; hashable). Ranges
    (checked by :func:`check_scene`) in docs/rendering.md "Renderer parameters".

    seed : int
        Seeds the ground texture, the pixel noise and the impulses.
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
        Standard deviation of the optics' Gaussian blur [px], 0 = none.
    sky : int
        Grey of the pixels that do not see the ground.
    decoys : tuple of Decoy
        Other objects on the ground (estimators.imaging.decoys).
    code_id : int
        -1: the plain dark square of the paper; >= 0: the coded target, code
        ``fiducial.FAMILY[code_id]``.
    code_light : float
        Grey of the coded target's light cells minus ``ground_mean`` [grey levels].
    light_gradient, light_angle : float
        Illumination ``1 + g ((u - W/2) cos a + (n - H/2) sin a) / (W/2)`` (relative, rad).
    shadow_depth : float
        Share of the light a hard shadow removes (0 = no shadow); the shadow covers the
        ground half-plane ``(x - shadow_x) cos(shadow_angle) + (y - shadow_y)
        sin(shadow_angle) > 0``.
    shadow_x, shadow_y, shadow_angle : float
        A point of the shadow's edge [m] and the direction into the shadow [rad].
    salt_pepper : float
        Share of the pixels set to 0 or 255 (impulse noise of a sensor), 0 = none.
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
    code_id: int = -1
    code_light: float = 60.0
    light_gradient: float = 0.0
    light_angle: float = 0.0
    shadow_depth: float = 0.0
    shadow_x: float = 0.0
    shadow_y: float = 0.0
    shadow_angle: float = 0.0
    salt_pepper: float = 0.0


def check_scene(scene: Scene, cam: CameraIntrinsics = DEFAULT_CAMERA):
    """``(name, expected, value)`` of every parameter out of its range (docs/rendering.md)."""
    bad = []

    def need(ok, name, expected):
        if not ok:
            bad.append((name, expected, getattr(scene, name, None)))

    finite = all(math.isfinite(float(getattr(scene, n))) for n in (
        "half_size", "contrast", "ground_mean", "texture_std", "texel", "noise", "blur",
        "code_light", "light_gradient", "light_angle", "shadow_depth", "shadow_x", "shadow_y",
        "shadow_angle", "salt_pepper"))  # fmt: skip
    need(finite, "contrast", "finite scene parameters")
    need(scene.half_size > 0.0, "half_size", "> 0 m")
    need(1.0 <= abs(scene.contrast) <= 255.0, "contrast", "1 <= |contrast| <= 255 grey levels")
    need(0.0 <= scene.ground_mean <= 255.0, "ground_mean", "0 to 255 grey levels")
    need(0.0 <= scene.texture_std <= 64.0, "texture_std", "0 to 64 grey levels")
    need(scene.texel > 0.0, "texel", "> 0 m")
    need(0.0 <= scene.noise <= 32.0, "noise", "0 to 32 grey levels")
    need(0.0 <= scene.blur <= MAX_BLUR, "blur", f"0 to {MAX_BLUR} px")
    need(len(scene.decoys) <= MAX_OBJECTS, "decoys", f"at most {MAX_OBJECTS} objects")
    need(-1 <= scene.code_id < len(FAMILY), "code_id", f"-1 (plain) or 0 to {len(FAMILY) - 1}")
    need(0.0 <= scene.light_gradient <= 0.8, "light_gradient", "0 to 0.8")
    need(0.0 <= scene.shadow_depth <= 0.9, "shadow_depth", "0 to 0.9")
    need(0.0 <= scene.salt_pepper <= 0.2, "salt_pepper", "0 to 0.2")
    side = max(int(cam.width), int(cam.height))
    if side > MAX_IMAGE_SIDE or min(int(cam.width), int(cam.height)) < 8:
        bad.append(("width", f"an image side of 8 to {MAX_IMAGE_SIDE} px", side))
    return bad


def _shapes(scene: Scene, target_pose):
    """(z_plane, grey, kind, geometry) of every object: decoys first, then the target (and
    the light cells of a coded object after it)."""
    out = []
    light = scene.ground_mean + scene.code_light
    for d in scene.decoys:
        grey = scene.ground_mean + d.contrast
        if d.kind == "disc":
            out.append((0.0, grey, "ellipse", ((d.x, d.y), d.half_x, d.half_x, 0.0)))
        elif d.kind == "ellipse":
            out.append((0.0, grey, "ellipse", ((d.x, d.y), d.half_x, d.half_y, d.psi)))
        else:
            out.append((0.0, grey, "poly", d.vertices()))
            if d.code >= 0:
                out.extend(_cells(d.code, d.half_x, (d.x, d.y, 0.0, d.psi), light))
    vt = target_vertices(target_pose, scene.half_size)
    out.append((float(vt[0, 2]), scene.ground_mean + scene.contrast, "poly", vt[:, :2]))
    if scene.code_id >= 0:
        out.extend(_cells(scene.code_id, scene.half_size, target_pose, light))
    return out


def _cells(code_id: int, half_size: float, pose, grey: float):
    """The light cells of a coded square at ``pose = (x, y, z, psi)``, as polygons."""
    x, y, z, psi = (float(v) for v in pose)
    c, s = math.cos(psi), math.sin(psi)
    rot = np.array([[c, -s], [s, c]])
    return [(z, grey, "poly", cell @ rot.T + (x, y)) for cell in light_cells(code_id, half_size)]


def _lens_margin(cam: CameraIntrinsics, distortion: LensDistortion, lens_map) -> float:
    """Largest distance between a raw pixel and its ideal coordinates [px] (bounding boxes
    of ideal points are widened by it)."""
    if lens_map is None:
        return 0.0
    u = np.arange(int(cam.width)) + 0.5
    n = np.arange(int(cam.height)) + 0.5
    edge_u = np.concatenate([lens_map[0][0] - u, lens_map[0][-1] - u])
    edge_n = np.concatenate([lens_map[1][:, 0] - n, lens_map[1][:, -1] - n])
    return float(max(np.abs(edge_u).max(), np.abs(edge_n).max())) + 1.0


def render(
    scene: Scene,
    R_c,
    O_c,
    target_pose,
    intrinsics: CameraIntrinsics = DEFAULT_CAMERA,
    frame_index: int = 0,
    window=None,
    *,
    distortion: LensDistortion = NO_DISTORTION,
    motion=(0.0, 0.0),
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
        Selects this frame's pixel noise and impulses.
    window : (r0, r1, c0, c1), optional
        Render only these rows and columns, each pixel the value it has in the whole image;
        the other pixels are ``sky``. Ignored with blur or motion (which mix neighbouring
        pixels).
    distortion : LensDistortion
        The lens (Brown-Conrady); zero: the ideal pinhole, bit for bit the image without it.
    motion : (du, dn)
        The image's displacement during the exposure [px] (the camera's motion; 0: none).

    Returns
    -------
    ndarray of uint8, shape (height, width): ``img[n_index, u_index]``. A non-finite pose or
    a camera not above the ground gives a uniform ``sky`` image (no exception).
    """
    height, width = int(intrinsics.height), int(intrinsics.width)
    du, dn = (float(v) for v in motion)
    moving = math.hypot(du, dn) > 1e-3 and math.isfinite(du + dn)
    if not valid_pose(R_c, O_c) or not np.all(np.isfinite(np.asarray(target_pose, float))):
        return np.full((height, width), scene.sky, dtype=np.uint8)
    O_c = np.asarray(O_c, dtype=float)
    whole = (0, height, 0, width)
    mixing = scene.blur > 0.0 or moving
    w = whole if window is None or mixing else clip_box(window, whole)
    if w is None:
        return np.full((height, width), scene.sky, dtype=np.uint8)
    wr0, wr1, wc0, wc1 = w
    lens_map = None if distortion.is_zero else ideal_map(intrinsics, distortion)
    margin = _lens_margin(intrinsics, distortion, lens_map)
    if O_c[2] <= H_MIN:
        img = np.full((wr1 - wr0, wc1 - wc0), scene.sky, dtype=np.uint8)
        ground = None
    else:
        img, ground = ground_image(scene, R_c, O_c, intrinsics, height, width, w, lens_map)
    shapes = _shapes(scene, target_pose) if O_c[2] > H_MIN else []
    lit = scene.light_gradient > 0.0 or scene.shadow_depth > 0.0
    img_f = img.astype(np.float32) if (mixing or lit) else None
    planes = {}  # z -> (H, H^-1): the decoys share the ground's
    for z_plane, grey, kind, geom in shapes:
        if O_c[2] - z_plane <= H_MIN:
            continue
        if z_plane not in planes:
            H = plane_homography(R_c, O_c, z_plane, intrinsics)
            planes[z_plane] = (H, np.linalg.inv(H))
        H, Hinv = planes[z_plane]
        if kind == "ellipse":
            (cx, cy), hx, hy, psi = geom
            r = max(hx, hy)
            square = np.array([(cx + r * sx, cy + r * sy) for sx, sy in VERTEX_SIGNS])
            box = clip_box(bbox(H, square, 2.0, height, width, margin), w)
            if box is None:
                continue
            cov = ellipse_coverage(Hinv, (cx, cy), hx, hy, psi, box_coords(box, lens_map))
        else:
            box = clip_box(bbox(H, geom, 2.0, height, width, margin), w)
            if box is None:
                continue
            cov = polygon_coverage(Hinv, polygon_lines(geom), box_coords(box, lens_map))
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
        img = _light_and_blur(scene, img_f, R_c, O_c, intrinsics, w, lens_map, (du, dn))
    if scene.noise > 0.0:
        img = add_noise(img, scene, frame_index, height, width, w)
    if scene.salt_pepper > 0.0:
        salt_and_pepper(img, scene.seed, scene.salt_pepper, frame_index, w, height, width)
    if w != whole:
        full = np.full((height, width), scene.sky, dtype=np.uint8)
        full[wr0:wr1, wc0:wc1] = img
        img = full
    return img


def _light_and_blur(scene, img_f, R_c, O_c, cam, w, lens_map, motion) -> np.ndarray:
    """Illumination (gradient, shadow), optical blur and motion blur of the float image
    ``img_f`` of window ``w``; the result rounded and clipped to uint8."""
    height, width = int(cam.height), int(cam.width)
    if scene.light_gradient > 0.0:
        img_f *= light_gain(scene.light_gradient, scene.light_angle, w, width, height)
    if scene.shadow_depth > 0.0 and O_c[2] > H_MIN:
        c, s = math.cos(scene.shadow_angle), math.sin(scene.shadow_angle)
        line = (c, s, -(c * scene.shadow_x + s * scene.shadow_y))
        Hinv = np.linalg.inv(plane_homography(R_c, O_c, 0.0, cam))
        img_f *= shadow_gain(scene.shadow_depth, Hinv, line, box_coords(w, lens_map))
    if scene.blur > 0.0:
        img_f = gaussian_blur(img_f, float(scene.blur))
    if math.hypot(*motion) > 1e-3:
        img_f = motion_blur(img_f, *motion)
    return np.clip(np.rint(img_f), 0, 255).astype(np.uint8)
