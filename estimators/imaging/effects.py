"""What a flight's image adds to the scene (numpy only; docs/rendering.md "Light, blur and
noise"): illumination (a linear gradient across the image, a hard shadow on the ground), the
optics' Gaussian blur, the motion blur of the exposure and the sensor's salt-and-pepper
pixels. The textured ground, the objects and the additive noise are in
:mod:`estimators.imaging.ground` and :mod:`estimators.imaging.scene`.

Order of the image formation (:func:`estimators.imaging.scene.render`): radiance of the ground
and the objects, times the illumination (gradient and shadow); blurred by the optics and by
the motion during the exposure; then the sensor: additive Gaussian noise, rounding, clipping,
and the salt-and-pepper pixels.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from .coverage import box_coords

#: Margin of the per-frame impulse tile beyond the image [px] (the range of its offset).
_IMPULSE_MARGIN = 128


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


def motion_kernel(du: float, dn: float) -> dict[tuple[int, int], float]:
    """The exposure's line kernel: ``{(row offset, col offset): weight}``.

    The image moved by ``(du, dn)`` px during the exposure (uniformly in time), so each pixel
    averages the sharp image along the segment ``t (du, dn)``, ``t in [-1/2, 1/2]`` (centred:
    edges are widened, not displaced). The segment is sampled at ``ceil(4 L) + 1`` points
    (``L = |(du, dn)|``), each splatted bilinearly on the pixel grid; the weights sum to 1.
    """
    length = math.hypot(du, dn)
    count = int(math.ceil(4.0 * length)) + 1
    kernel: dict[tuple[int, int], float] = {}
    for t in np.linspace(-0.5, 0.5, count):
        x, y = t * du, t * dn
        i, j = math.floor(y), math.floor(x)
        fy, fx = y - i, x - j
        for di, dj, w in ((0, 0, (1 - fy) * (1 - fx)), (0, 1, (1 - fy) * fx),
                          (1, 0, fy * (1 - fx)), (1, 1, fy * fx)):  # fmt: skip
            if w > 0.0:
                kernel[(i + di, j + dj)] = kernel.get((i + di, j + dj), 0.0) + w / count
    return kernel


def motion_blur(img_f: np.ndarray, du: float, dn: float) -> np.ndarray:
    """The image averaged over the exposure's motion ``(du, dn)`` px (:func:`motion_kernel`):
    a weighted sum of shifted copies, edges replicated."""
    kernel = motion_kernel(du, dn)
    r = max(max(abs(a), abs(b)) for a, b in kernel)
    p = np.pad(img_f, r, mode="edge")
    h, w = img_f.shape
    out = np.zeros_like(img_f)
    for (di, dj), wk in kernel.items():
        out += np.float32(wk) * p[r - di : r - di + h, r - dj : r - dj + w]
    return out


def light_gain(gradient: float, angle: float, window, width: int, height: int) -> np.ndarray:
    """Illumination factor of the pixels of ``window``: ``1 + gradient ((u - W/2) cos a +
    (n - H/2) sin a) / (W/2)``, a linear gradient across the image (``gradient`` the relative
    change from the centre to the middle of the edge along ``a``), float32."""
    u, n = box_coords(window)
    c, s = math.cos(angle), math.sin(angle)
    row = (gradient * c * (u - 0.5 * width) / (0.5 * width)).astype(np.float32)
    col = (1.0 + gradient * s * (n - 0.5 * height) / (0.5 * width)).astype(np.float32)
    return row + col


def shadow_gain(depth: float, Hinv, line, coords) -> np.ndarray:
    """Illumination factor under a hard shadow: ``1 - depth c`` with ``c`` the coverage of
    the ground half-plane ``line . (x, y, 1) > 0`` (the shadow side; the edge anti-aliased as
    the objects' edges, estimators.imaging.coverage) at the pixels ``coords``, float32."""
    u, n = coords
    a, b, c = np.asarray(line, dtype=float) @ Hinv
    norm = math.hypot(a, b)
    if norm == 0.0:
        return np.ones(np.broadcast(u, n).shape, np.float32)
    cover = np.clip((a / norm) * u + ((b / norm) * n + (c / norm + 0.5)), 0.0, 1.0)
    return (1.0 - depth * cover).astype(np.float32)


@lru_cache(maxsize=8)
def _impulse_tile(seed: int, fraction: float, height: int, width: int) -> np.ndarray:
    """Seeded impulses: +1 (salt) and -1 (pepper), each with probability ``fraction / 2``."""
    rng = np.random.default_rng([int(seed), 7])
    u = rng.random((height + _IMPULSE_MARGIN, width + _IMPULSE_MARGIN))
    tile = np.zeros(u.shape, np.int8)
    tile[u < 0.5 * fraction] = -1
    tile[u > 1.0 - 0.5 * fraction] = 1
    tile.setflags(write=False)
    return tile


def salt_and_pepper(img: np.ndarray, seed: int, fraction: float, frame_index: int, window,
                    height: int, width: int) -> np.ndarray:  # fmt: skip
    """Set a share ``fraction`` of the pixels to 255 or 0 (half each), in place; ``img`` holds
    the pixels of ``window`` of a (height, width) image. A window of a seeded impulse tile at
    a per-frame offset: each frame's impulses are a shifted copy of one field, as the noise."""
    r0, r1, c0, c1 = window
    tile = _impulse_tile(int(seed), float(fraction), int(height), int(width))
    rng = np.random.default_rng([int(seed), 8, int(frame_index) & 0xFFFFFFFF])
    i, j = (int(v) for v in rng.integers(0, _IMPULSE_MARGIN, 2))
    part = tile[i + r0 : i + r1, j + c0 : j + c1]
    img[part > 0] = 255
    img[part < 0] = 0
    return img
