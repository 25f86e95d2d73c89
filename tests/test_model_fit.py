"""The model fit of the target's image (estimators.imaging.model_fit) and its candidates
(estimators.imaging.refit): the closed-form derivatives against central differences, the
coverage against the exact area, the fit against the exact projection of a rendered target
(the project's renderer, exact coverage), the blur it measures against the one rendered, and
the surround test that keeps a robust fit from carving a square out of a larger object."""

from __future__ import annotations

import math

import numpy as np

from estimators.imaging.detector import level_rotation
from estimators.imaging.lens import NO_DISTORTION
from estimators.imaging.model_fit import (
    Window,
    _model,
    corners_of,
    fit,
    heading,
    levelling,
    start,
    to_levelled,
)
from estimators.imaging.refit import dark_surround
from estimators.imaging.scene import (
    Scene,
    camera_pose,
    project_points,
    render,
    target_vertices,
)
from estimators.parameters import CameraIntrinsics

CAM = CameraIntrinsics()


def _pixels(h=30, w=30):
    u = np.tile(np.arange(w, dtype=float) + 0.5 - w / 2, h)
    n = np.repeat(np.arange(h, dtype=float) + 0.5 - h / 2, w)
    return np.vstack([u, n, np.ones_like(u)]).astype(np.float32)


def test_derivatives_match_central_differences():
    """dC/dtheta of the closed form against central differences of C, on a tilted view's
    levelling (the lines' normalisation through G matters) and anisotropic blur."""
    G = levelling(level_rotation(camera_pose(0.0, 0.0, 10.0, 0.25, -0.15, 0.3)[0]), CAM)
    G = G @ np.array([[1.0, 0.0, 300.0], [0.0, 1.0, 200.0], [0.0, 0.0, 1.0]])
    p = _pixels()
    c0 = to_levelled(G, [(0.0, 0.0)])[0]
    theta = np.array([c0[0] + 0.3, c0[1] - 0.2, 0.4, math.log(6.0), math.log(5.5),
                      math.log(0.8), math.log(2.5), math.log(1.2)])  # fmt: skip
    _, dC, _ = _model(theta, G, p)
    for k in range(8):
        h = 1e-2  # float32 coverage: smaller steps measure its rounding
        up, down = theta.copy(), theta.copy()
        up[k] += h
        down[k] -= h
        numeric = (_model(up, G, p, False)[0].astype(float)
                   - _model(down, G, p, False)[0].astype(float)) / (2 * h)  # fmt: skip
        scale = max(float(np.abs(numeric).max()), 1e-3)
        assert float(np.abs(dC[k] - numeric).max()) <= 0.02 * scale, k


def test_coverage_sums_to_the_square_area():
    """A level view: the coverage summed over the pixels is the rectangle's area (the edge
    profiles are symmetric about the sides: the blur moves no mass), whatever the blur."""
    G = np.eye(3)
    p = _pixels(40, 40)
    for blur, motion in ((0.05, 0.05), (1.0, 3.0)):
        theta = start((0.3, -0.4), 7.0, 0.35, blur, motion)
        theta[4] = math.log(5.0)
        cover, _, _ = _model(theta, G, p, False)
        assert abs(float(cover.sum()) - 4 * 7.0 * 5.0) < 0.02 * 140.0


def _view(height=12.0, motion=(0.0, 0.0), blur=0.0, texture=12.0):
    R_c, O_c = camera_pose(0.0, 0.0, height, 0.05, -0.04, 0.2)
    target = (0.3, -0.2, 0.0, 0.5)
    uu, nn, _ = project_points(R_c, O_c, target_vertices(target, 0.2), CAM)
    img = render(Scene(blur=blur, texture_std=texture), R_c, O_c, target, CAM, 0, motion=motion)
    R_vc = level_rotation(R_c)
    return img, R_vc, uu, nn, CAM.fu * 0.4 / O_c[2]


def _fit(img, R_vc, uu, nn, side, offset=(1.5, -1.0)):
    G = levelling(R_vc, CAM)
    cu, cn = float(np.mean(uu)) + offset[0], float(np.mean(nn)) + offset[1]
    r = int(side) + 5
    r0, c0 = int(cn) - r, int(cu) - r
    sub = img[r0 : r0 + 2 * r + 1, c0 : c0 + 2 * r + 1]
    psi = heading(sub, G, (cu, cn))
    res = fit(Window(sub, (r0, c0)), G, start(to_levelled(G, [(cu, cn)])[0], 0.45 * side, psi),
              0.5 * side)  # fmt: skip
    truth = np.column_stack([uu, nn])
    err = min(float(np.sqrt(np.mean(np.sum((np.roll(q, k, axis=0) - truth) ** 2, 1))))
              for q in (res["corners"], res["corners"][::-1]) for k in range(4))  # fmt: skip
    return res, err


def test_fit_finds_a_small_targets_corners_from_an_offset_start():
    """A 6.7 px target (30 m), the start 1.2 px off: the model's corners are the detector's
    (refit.LINE_FIT_SIDE) and within 0.3 px of the exact projection."""
    img, R_vc, uu, nn, side = _view(height=30.0)
    res, err = _fit(img, R_vc, uu, nn, side, offset=(1.0, -0.7))
    assert res is not None and err < 0.3
    assert abs(res["aspect"] - 1.0) < 0.06
    img, R_vc, uu, nn, side = _view(height=30.0, texture=0.0)  # the grey: 140 and 70
    res, err = _fit(img, R_vc, uu, nn, side, offset=(1.0, -0.7))
    assert err < 0.2 and abs(res["contrast"] - 70.0) < 3.0 and abs(res["ground"] - 140.0) < 3.0


def test_fit_of_a_large_target_lands_within_the_line_fits_reach():
    """A 16.7 px target, the start 1.8 px off: within 2 px (the line fits, started there,
    refine it in bands of corners.FIRST_BAND = 2.5 px), exactly on it from a centred start."""
    img, R_vc, uu, nn, side = _view()
    assert _fit(img, R_vc, uu, nn, side)[1] < 2.0
    res, err = _fit(img, R_vc, uu, nn, side, offset=(0.0, 0.0))
    assert res["converged"] and err < 0.1


def test_fit_measures_the_motion_blur_it_is_not_told():
    """A 6 px motion along u: the sides across it spread by 6 / sqrt(12) = 1.7 px (plus the
    pixel's 0.3), the sides along it stay sharp; the corners still within 0.3 px."""
    img, R_vc, uu, nn, side = _view(motion=(6.0, 0.0))
    res, err = _fit(img, R_vc, uu, nn, side, offset=(0.0, 0.0))
    assert err < 0.3
    assert float(res["blur"].max()) > 1.4 and float(res["blur"].min()) < 1.3


def test_a_square_carved_out_of_a_larger_object_has_a_dark_surround():
    work = np.full((60, 60), 140, np.uint8)
    corners = np.array([(25.0, 25.0), (35.0, 25.0), (35.0, 35.0), (25.0, 35.0)])
    work[25:35, 25:35] = 70
    assert dark_surround(work, corners, 140.0, 70.0, CAM, NO_DISTORTION) == 0.0
    work[25:35, 10:50] = 70  # a bar through it: the square's two sides are not edges
    assert dark_surround(work, corners, 140.0, 70.0, CAM, NO_DISTORTION) >= 0.2


def test_corners_of_the_start_are_its_square():
    G = np.eye(3)
    q = corners_of(start((10.0, 20.0), 5.0, 0.0), G)
    np.testing.assert_allclose(np.sort(q[:, 0]), [5.0, 5.0, 15.0, 15.0])
    np.testing.assert_allclose(np.sort(q[:, 1]), [15.0, 15.0, 25.0, 25.0])
