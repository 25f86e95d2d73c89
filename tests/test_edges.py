"""The sides refitted with a ground of their own (estimators.imaging.edges): the pixel's
coverage against a supersampled pixel and its derivative against central differences, and
the corners of squares drawn by exact coverage on rough ground against their exact vertices,
where the gradient line fits are pulled off by the ground's own gradients."""

from __future__ import annotations

import math

import numpy as np
import pytest

from estimators.imaging.corners import refine_corners
from estimators.imaging.edges import level_edges, pixel_coverage


@pytest.mark.parametrize("angle", [0.0, 0.2, math.pi / 4, 1.1, 2.5])
def test_coverage_matches_a_supersampled_pixel(angle):
    """``F(s)`` is the share of a unit pixel inside the half-plane whose edge passes ``s``
    from the pixel's centre (counted on a 400 x 400 grid of the pixel) at any angle."""
    nu, nn = math.cos(angle), math.sin(angle)
    g = (np.arange(400) + 0.5) / 400 - 0.5
    x, y = np.meshgrid(g, g)
    for s in np.linspace(-0.9, 0.9, 19):
        exact = float(np.mean(x * nu + y * nn < s))  # inside: toward -normal from the edge
        value, _ = pixel_coverage(np.array([s]), nu, nn)
        assert abs(value[0] - exact) < 0.004 + (0.01 if min(abs(nu), abs(nn)) < 0.02 else 0)
    s = np.linspace(-0.8, 0.8, 33)
    h = 1e-5
    _, slope = pixel_coverage(s, nu, nn)
    numeric = (pixel_coverage(s + h, nu, nn)[0] - pixel_coverage(s - h, nu, nn)[0]) / (2 * h)
    assert np.allclose(slope, numeric, atol=1e-3)


def _square_image(vertices, ground, target=70.0, ss=16):
    """The square ``vertices`` (4, 2) [px] filled with ``target`` over the ground ``ground``
    (an array of pixel greys, each uniform over its pixel), by exact coverage at ``ss`` x
    ``ss`` samples a pixel."""
    h, w = ground.shape
    g = (np.arange(w * ss) + 0.5) / ss
    u, n = np.meshgrid(g, g)
    inside = np.ones(u.shape, dtype=bool)
    for k in range(4):
        (u0, n0), (u1, n1) = vertices[k], vertices[(k + 1) % 4]
        inside &= (u1 - u0) * (n - n0) - (n1 - n0) * (u - u0) > 0
    fine = np.where(inside, target, np.repeat(np.repeat(ground, ss, axis=0), ss, axis=1))
    return fine.reshape(h, ss, w, ss).mean(axis=(1, 3))


def _rough_ground(rng, size=48, sigma=3.0):
    """Gaussian-filtered white noise of unit spread (a ground rough at a few pixels: the
    target touches its dark patches on some sides)."""
    x = np.arange(-12, 13)
    kern = np.exp(-(x**2) / (2 * sigma**2))
    kern /= kern.sum()
    z = rng.standard_normal((size + 24, size + 24))
    z = np.apply_along_axis(lambda r: np.convolve(r, kern, "valid"), 1, z)
    z = np.apply_along_axis(lambda r: np.convolve(r, kern, "valid"), 0, z)
    return z / z.std()


def _rms(a, b):
    errs = [np.sqrt(np.mean(np.sum((np.roll(a, -j, axis=0) - b) ** 2, axis=1))) for j in range(4)]
    return min(errs)


def test_sides_on_rough_ground_reach_the_exact_vertices():
    """Ten squares of 10 to 24 px at any rotation, 70 grey levels below a ground of texture
    std 12 at a scale of 3 px, noise 2: the gradient line fits (started 0.7 px off) miss the
    exact vertices by 0.28 px RMS, the refitted sides by 0.05 (bars 0.2 and 0.08)."""
    rng = np.random.default_rng(3)
    lines, refitted = [], []
    for _ in range(10):
        side, angle = rng.uniform(10.0, 24.0), rng.uniform(0.0, math.pi / 2)
        c, s = math.cos(angle), math.sin(angle)
        half = 0.5 * side * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], dtype=float)
        vertices = 24.0 + rng.uniform(-1, 1, 2) + half @ np.array([[c, s], [-s, c]])
        ground = 140.0 + 12.0 * _rough_ground(rng)
        img = _square_image(vertices, ground) + rng.normal(0.0, 2.0, ground.shape)
        img = img.astype(np.float32)
        start = vertices + rng.uniform(-0.7, 0.7, (4, 2))
        corners, spreads = refine_corners(img, start, True)
        lines.append(_rms(corners, vertices))
        refitted.append(_rms(level_edges(img, corners, spreads), vertices))
    assert math.sqrt(np.mean(np.square(lines))) > 0.2
    assert math.sqrt(np.mean(np.square(refitted))) < 0.08


def test_a_blurred_side_keeps_its_line():
    """Sides whose gradient profile is wider than a sharp edge's (a blur) are not refitted:
    the corners come back as they went in."""
    vertices = np.array([[14.0, 14.0], [34.0, 14.0], [34.0, 34.0], [14.0, 34.0]])
    img = _square_image(vertices, np.full((48, 48), 150.0))
    corners = vertices + 0.3
    out = level_edges(img.astype(np.float32), corners, np.full(4, 2.0))
    assert np.array_equal(out, corners)


def _off_line(points, a, b):
    """Distances (k,) of ``points`` (k, 2) from the line through ``a`` and ``b``."""
    t = (b - a) / np.hypot(*(b - a))
    return np.abs((points[:, 0] - a[0]) * t[1] - (points[:, 1] - a[1]) * t[0])


def test_a_wide_side_is_refitted_only_when_its_opposite_side_is_sharp():
    """A side of spread 1.4 px is kept as the line fit left it when the opposite side is as
    wide (a blur, which widens opposite sides alike: the refit's sharp profile would not be
    its profile), and refitted when the opposite side is sharp (the texture widens one side):
    corners 0 and 1 lie on side 0's line, 2 and 3 on side 2's."""
    rng = np.random.default_rng(3)
    vertices = np.array([[14.3, 13.6], [34.1, 16.2], [31.5, 36.0], [11.7, 33.4]])
    ground = 140.0 + 12.0 * _rough_ground(rng)
    img = (_square_image(vertices, ground) + rng.normal(0.0, 2.0, ground.shape)).astype(np.float32)
    corners, _ = refine_corners(img, vertices + 0.4, True)
    kept = level_edges(img, corners, np.array([1.4, 0.6, 1.4, 0.6]))
    assert np.all(_off_line(kept[:2], corners[0], corners[1]) < 1e-9)
    assert np.all(_off_line(kept[2:], corners[2], corners[3]) < 1e-9)
    refitted = level_edges(img, corners, np.array([1.4, 0.6, 0.6, 0.6]))
    assert np.max(_off_line(refitted[:2], corners[0], corners[1])) > 0.01
