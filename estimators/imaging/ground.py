"""The textured ground plane of the rendered image (numpy only): the periodic texture tile,
the seeded pixel-noise tile and the image-to-ground homography pass (docs/rendering.md).

The functions take the scene (:class:`estimators.imaging.scene.Scene`, read by attribute: ``seed``,
``ground_mean``, ``texture_std``, ``texel``, ``noise``, ``sky``) without importing its module.
"""

from __future__ import annotations

import threading
from functools import lru_cache

import numpy as np

from ..vision.equations import CameraIntrinsics
from .projection import intrinsic_matrix

#: Side of the periodic texture tile [texels] (a power of two: the wrap is a bit mask).
TILE = 1024
#: Texel offset added to the ground coordinates so that they stay positive (a multiple of TILE).
_TEXEL_OFFSET = 32.0 * TILE
#: Margin of the per-frame noise tile beyond the image [px] (the range of the random offset).
_NOISE_MARGIN = 128


def _value_noise(rng: np.random.Generator, size: int, cell: int) -> np.ndarray:
    """Periodic value noise: uniform values on a grid of ``cell`` texels, smoothstep-bilinear."""
    m = size // cell
    grid = rng.uniform(-1.0, 1.0, (m, m))
    t = (np.arange(size) % cell) / cell
    w = t * t * (3.0 - 2.0 * t)  # smoothstep weights
    i0 = np.arange(size) // cell
    i1 = (i0 + 1) % m
    rows = grid[i0] * (1.0 - w)[:, None] + grid[i1] * w[:, None]
    return rows[:, i0] * (1.0 - w)[None, :] + rows[:, i1] * w[None, :]


@lru_cache(maxsize=8)
def texture_tile(seed: int, ground_mean: float, texture_std: float) -> np.ndarray:
    """The ground texture, a flat uint8 array of TILE x TILE texels (row = y texel index).

    Three octaves of periodic value noise (cells of 128, 32 and 8 texels, amplitudes 1, 1/2,
    1/4), scaled to mean ``ground_mean`` and standard deviation ``texture_std``.
    """
    rng = np.random.default_rng([int(seed), 1])
    field = sum(a * _value_noise(rng, TILE, c) for c, a in ((128, 1.0), (32, 0.5), (8, 0.25)))
    field = (field - field.mean()) / field.std()
    tile = np.clip(np.rint(ground_mean + texture_std * field), 0, 255).astype(np.uint8)
    tile.setflags(write=False)
    return tile.ravel()


@lru_cache(maxsize=8)
def _noise_tile(seed: int, noise: float, height: int, width: int) -> np.ndarray:
    """Seeded Gaussian noise (std ``noise``), rounded to int16, larger than the image."""
    rng = np.random.default_rng([int(seed), 2])
    tile = rng.standard_normal((height + _NOISE_MARGIN, width + _NOISE_MARGIN))
    tile = np.rint(noise * tile).astype(np.int16)
    tile.setflags(write=False)
    return tile


@lru_cache(maxsize=8)
def _noise_tile_u8(seed: int, noise: float, height: int, width: int):
    """The noise tile as uint8 (two's complement of int8) and its (min, max), or None when it
    does not fit in int8: added to a uint8 image with wrap-around, it gives the exact sum
    wherever the sum stays within 0..255."""
    tile = _noise_tile(seed, noise, height, width)
    lo, hi = int(tile.min()), int(tile.max())
    if lo < -128 or hi > 127:
        return None
    u8 = tile.astype(np.int8).view(np.uint8)
    u8.setflags(write=False)
    return u8, lo, hi


def add_noise(img: np.ndarray, scene, frame_index: int, height: int, width: int,
              window) -> np.ndarray:  # fmt: skip
    """``img`` (uint8, the pixels of ``window`` of a (height, width) image) plus this frame's
    noise (:func:`frame_noise`), rounded and clipped to 0..255. When no sum can leave 0..255
    (the image's extremes plus the tile's) the uint8 addition with wrap-around is exact: one
    pass instead of four (widen, add, clip, narrow)."""
    r0, r1, c0, c1 = window
    packed = _noise_tile_u8(scene.seed, float(scene.noise), height, width)
    if packed is not None and img.size:
        u8, lo, hi = packed
        if int(img.min()) + lo >= 0 and int(img.max()) + hi <= 255:
            noise = _frame_window(u8, scene, frame_index, height, width)[r0:r1, c0:c1]
            return np.add(img, noise, out=img if img.flags.writeable else None)
    noisy = img.astype(np.int16)
    noisy += frame_noise(scene, frame_index, height, width)[r0:r1, c0:c1]
    return np.clip(noisy, 0, 255, out=noisy).astype(np.uint8)


def frame_noise(scene, frame_index: int, height: int, width: int) -> np.ndarray:
    """This frame's noise: a window of the noise tile at a seeded offset and flip (a view)."""
    tile = _noise_tile(scene.seed, float(scene.noise), height, width)
    return _frame_window(tile, scene, frame_index, height, width)


def _frame_window(tile, scene, frame_index: int, height: int, width: int) -> np.ndarray:
    """The (height, width) window of a noise tile at the frame's seeded offset and flip."""
    rng = np.random.default_rng([int(scene.seed), 3, int(frame_index) & 0xFFFFFFFF])
    i, j, flip = rng.integers(0, _NOISE_MARGIN, 2).tolist() + [int(rng.integers(0, 4))]
    window = tile[i : i + height, j : j + width]
    return window[:: 1 - 2 * (flip & 1), :: 1 - 2 * (flip >> 1)]


_LOCAL = threading.local()


def _workspace(height: int, width: int) -> dict:
    """Scratch arrays of the ground pass, reused between calls (per thread and image size):
    fresh 1-2 MB arrays cost page faults on every call, about as much as the arithmetic."""
    cache = getattr(_LOCAL, "work", None)
    if cache is None or cache["shape"] != (height, width):
        shape = (height, width)
        cache = {
            "shape": shape,
            "dz": np.empty(shape, np.float32),
            "tx": np.empty(shape, np.float32),
            "ty": np.empty(shape, np.float32),
            "ix": np.empty(shape, np.int32),
            "iy": np.empty(shape, np.int32),
            "index": np.empty(shape, np.int64),
        }
        _LOCAL.work = cache
    return cache


# -- ground ------------------------------------------------------------------------------------


def ground_image(
    scene, R_c, O_c, cam: CameraIntrinsics, height: int, width: int, window=None, lens_map=None
):
    """The textured ground and sky: (uint8 image, ground mask or None when all is ground).

    ``window = (r0, r1, c0, c1)``: only those rows and columns (the arrays are of the
    window's shape), each pixel the same value as in the whole image. ``lens_map``: the ideal
    pinhole coordinates of every pixel centre (estimators.imaging.lens.ideal_map), through
    which the rays are traced when the lens distorts (the linear functions below are then
    evaluated on the mapped coordinates, 4 passes each instead of 1).

    The ray through pixel centre (u, n) is ``d = A (u, n, 1)``, ``A = R_c K^-1``; in texels
    ``tx = ox + (-O_z/texel) d_x / d_z`` (``ox`` the camera x in texels), i.e.
    ``tx = (ox d_z - (O_z/texel) d_x) / d_z``: three linear functions of (u, n) and one
    division each for tx, ty. ``ty`` is computed times TILE, so that clearing the low bits of
    ``int(TILE ty)`` gives the row offset ``TILE floor(ty)`` directly. Whole-image passes:
    3 linear, 2 divisions, 2 casts, 2 masks, 1 or (into int64, numpy's index type) and
    1 gather = 11 (plus 2 when the horizon is in view).
    """
    O_c = np.asarray(O_c, dtype=float)
    A = np.asarray(R_c, dtype=float) @ np.linalg.inv(intrinsic_matrix(cam))
    oz = O_c[2] / scene.texel
    ox = (O_c[0] / scene.texel) % TILE + _TEXEL_OFFSET
    oy = (O_c[1] / scene.texel) % TILE + _TEXEL_OFFSET
    num_x = ox * A[2] - oz * A[0]  # coefficients of the numerator of tx in (u, n, 1)
    num_y = TILE * (oy * A[2] - oz * A[1])  # of TILE ty
    r0, r1, c0, c1 = (0, height, 0, width) if window is None else window
    u = np.arange(c0, c1, dtype=np.float64) + 0.5
    n = (np.arange(r0, r1, dtype=np.float64) + 0.5)[:, None]

    work = _workspace(r1 - r0, c1 - c0)

    if lens_map is None:

        def linear(c, out):
            row = (c[0] * u).astype(np.float32)
            return np.add(row, (c[1] * n + c[2]).astype(np.float32), out=out)

        corners = np.array([[0, 0, 1], [width, 0, 1], [0, height, 1], [width, height, 1]], float)
    else:
        mu, mn = lens_map[0][r0:r1, c0:c1], lens_map[1][r0:r1, c0:c1]

        def linear(c, out):
            out[...] = c[0] * mu + (c[1] * mn + c[2])
            return out

        ends = ((0, 0), (0, -1), (-1, 0), (-1, -1))
        corners = np.array([[lens_map[0][e], lens_map[1][e], 1.0] for e in ends])
    sky_in_view = not bool(np.all(corners @ A[2] < 0.0))
    with np.errstate(all="ignore"):
        dz = linear(A[2], work["dz"])
        tx = linear(num_x, work["tx"])
        np.divide(tx, dz, out=tx)
        ty = linear(num_y, work["ty"])
        np.divide(ty, dz, out=ty)
        ix, iy, index = work["ix"], work["iy"], work["index"]
        ix[...] = tx
        iy[...] = ty
    np.bitwise_and(ix, TILE - 1, out=ix)
    np.bitwise_and(iy, (TILE - 1) * TILE, out=iy)
    np.bitwise_or(iy, ix, out=index)
    tile = texture_tile(scene.seed, float(scene.ground_mean), float(scene.texture_std))
    img = tile.take(index)
    ground = None
    if sky_in_view:
        ground = dz < 0.0
        img[~ground] = scene.sky
    return img, ground
