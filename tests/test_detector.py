"""Tests of estimators.imaging.detector on images of estimators.imaging.scene.

Random poses: camera 4 to 25 m above the ground (target side 8 to 50 px), tilt up to 20 deg
in a random direction, any heading; the target at a random pixel, wholly in view. Detections
are compared with the exact projection (eq 31-33) modulo the cyclic start vertex; a
detection more than 3 px RMS from it is the wrong object.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from estimators.imaging.detector import Detection, detect, level_rotation
from estimators.imaging.scene import (
    Scene,
    camera_pose,
    place_decoys,
    project_points,
    random_view,
    render,
    target_vertices,
)
from estimators.vision.equations import CameraIntrinsics, virtual_rotation

CAM = CameraIntrinsics()
DEG = math.pi / 180.0
S = 0.2


def random_case(rng):
    """(attitude, R_c, O_c, target pose, exact u, exact n) with the whole target in view."""
    return random_view(rng, cam=CAM)


def expected_side(O_c, zt=0.0):
    return CAM.fu * 2 * S / (O_c[2] - zt)


def cyclic_error(det: Detection, uu, nn):
    """(RMS vertex error [px], shift k) minimising over the cyclic start: det vertex i+k ~ i."""
    du, dn = np.array(det.u), np.array(det.n)
    errs = [
        math.sqrt(np.mean((np.roll(du, -k) - uu) ** 2 + (np.roll(dn, -k) - nn) ** 2))
        for k in range(4)
    ]
    k = int(np.argmin(errs))
    return errs[k], k


def sweep(scene_of, frames, seed, **kwargs):
    """Detect on ``frames`` random cases: (errors of the right detections, misses, wrong)."""
    rng = np.random.default_rng(seed)
    errors, misses, wrong = [], [], 0
    for k in range(frames):
        (phi, theta, _), R_c, O_c, target, uu, nn = random_case(rng)
        scene = scene_of(rng, target)
        img = render(scene, R_c, O_c, target, CAM, frame_index=k)
        det = detect(
            img,
            expected_side(O_c),
            polarity=-1 if scene.contrast < 0 else 1,
            R_vc=virtual_rotation(phi, theta),
            **kwargs,
        )
        assert 0.0 <= det.confidence <= 1.0
        if not det.detected:
            misses.append((round(expected_side(O_c), 1), det.reason))
            continue
        err, _ = cyclic_error(det, uu, nn)
        if err > 3.0:
            wrong += 1
        else:
            errors.append(err)
    return np.array(errors), misses, wrong


def rms(errors):
    return math.sqrt(np.mean(errors**2))


def with_decoys(noise=2.0, count=6):
    def scene_of(rng, target):
        decoys = place_decoys(
            int(rng.integers(1 << 30)),
            target[:2],
            count,
            (1.0, 2.5),
            keep_out=[target[:2]],
            clearance=1.2,
        )
        return Scene(noise=noise, decoys=decoys)

    return scene_of


# -- accuracy and detection rate ---------------------------------------------------------------


def test_vertices_without_noise_within_0_3_px_rms():
    errors, misses, wrong = sweep(lambda rng, t: Scene(noise=0.0), 150, seed=1)
    assert len(misses) <= 1, misses  # >= 99 %
    assert wrong == 0
    assert rms(errors) <= 0.3


def test_vertices_with_the_default_noise_within_0_6_px_rms():
    errors, misses, wrong = sweep(lambda rng, t: Scene(), 150, seed=2)
    assert len(misses) <= 1, misses
    assert wrong == 0
    assert rms(errors) <= 0.6


def test_decoys_are_rejected():
    errors, misses, wrong = sweep(with_decoys(), 150, seed=3)
    assert wrong == 0 and len(misses) <= 1, misses
    assert rms(errors) <= 0.6


@pytest.mark.slow
@pytest.mark.parametrize("noise", [0.0, 2.0])
def test_long_sweeps(noise):
    """1000 frames each: detection >= 99 %, RMS within the bounds; with decoys the wrong
    object in <= 0.5 % of the frames."""
    errors, misses, wrong = sweep(lambda rng, t: Scene(noise=noise), 1000, seed=10)
    assert len(misses) <= 10 and wrong == 0
    assert rms(errors) <= (0.3 if noise == 0 else 0.6)
    errors, misses, wrong = sweep(with_decoys(noise), 1000, seed=11)
    assert len(misses) <= 10 and wrong <= 5
    assert rms(errors) <= 0.6


def test_bright_target_blur_and_no_tilt_information():
    """A bright target under a 0.8 px blur (the detector measures the blur, it is not told):
    RMS <= 0.4 px, at most 2 misses in 40 (heavy blur costs small targets)."""
    rng = np.random.default_rng(4)
    errors, misses = [], 0
    for k in range(40):
        (phi, theta, _), R_c, O_c, target, uu, nn = random_case(rng)
        scene = Scene(contrast=60.0, blur=0.8)
        img = render(scene, R_c, O_c, target, CAM, frame_index=k)
        det = detect(
            img,
            expected_side(O_c),
            polarity=1,
            R_vc=virtual_rotation(phi, theta),
        )
        if det.detected:
            errors.append(cyclic_error(det, uu, nn)[0])
        else:
            misses += 1
    assert misses <= 2 and rms(np.array(errors)) <= 0.4
    # a level camera needs no R_vc: the shape is matched in the image itself
    for k in range(10):
        R_c, O_c = camera_pose(0.0, 0.0, rng.uniform(4, 20), 0.0, 0.0, rng.uniform(-3, 3))
        target = (rng.uniform(-1, 1), rng.uniform(-1, 1), 0.0, rng.uniform(-3, 3))
        uu, nn, _ = project_points(R_c, O_c, target_vertices(target, S), CAM)
        det = detect(render(Scene(), R_c, O_c, target, CAM, k), expected_side(O_c))
        assert det.detected and cyclic_error(det, uu, nn)[0] < 0.6


# -- vertex order -------------------------------------------------------------------------------


def test_order_follows_the_projection_and_the_previous_detection():
    """The cyclic orientation is the projection's; without ``previous`` the first vertex is
    the projection's vertex 1 while the target's heading is within 45 deg of the camera's;
    with it, the start stays on the same physical vertex along a track."""
    rng = np.random.default_rng(5)
    for k in range(20):
        psi = rng.uniform(-math.pi, math.pi)
        R_c, O_c = camera_pose(0.0, 0.0, rng.uniform(5, 15), 0.05, -0.05, psi)
        target = (rng.uniform(-1, 1), rng.uniform(-1, 1), 0.0, psi + rng.uniform(-40, 40) * DEG)
        uu, nn, _ = project_points(R_c, O_c, target_vertices(target, S), CAM)
        det = detect(
            render(Scene(), R_c, O_c, target, CAM, k),
            expected_side(O_c),
            R_vc=virtual_rotation(0.05, -0.05),
        )
        err, shift = cyclic_error(det, uu, nn)
        assert err < 0.6 and shift == 0
    # a track: the target turns by 180 deg in 60 frames; the start vertex never jumps
    previous, shifts = None, set()
    R_c, O_c = camera_pose(0.0, 0.0, 8.0, 0.0, 0.0, 0.0)
    for k in range(60):
        target = (0.01 * k, 0.0, 0.0, 0.3 + math.pi * k / 60)
        uu, nn, _ = project_points(R_c, O_c, target_vertices(target, S), CAM)
        det = detect(
            render(Scene(), R_c, O_c, target, CAM, k), expected_side(O_c), previous=previous
        )
        assert det.detected
        shifts.add(cyclic_error(det, uu, nn)[1])
        previous = det
    assert len(shifts) == 1


def test_a_lost_roi_falls_back_to_the_full_frame():
    R_c, O_c = camera_pose(0.0, 0.0, 10.0, 0.0, 0.0, 0.0)
    far = Detection(True, (10.0, 20.0, 20.0, 10.0), (10.0, 10.0, 20.0, 20.0), 1.0)
    det = detect(render(Scene(), R_c, O_c, (1.0, 0.5, 0.0, 0.2)), expected_side(O_c), previous=far)
    assert det.detected


# -- edge cases ------------------------------------------------------------------------------


def test_target_cut_by_the_border_is_not_detected():
    R_c, O_c = camera_pose(0.0, 0.0, 6.0, 0.0, 0.0, 0.0)
    for xt in (3.84, 3.9, -3.85):  # straddling the right or the left border (u = 0 or 640)
        det = detect(render(Scene(), R_c, O_c, (xt, 0.0, 0.0, 0.3)), expected_side(O_c))
        assert not det.detected and "border" in det.reason


@pytest.mark.parametrize(
    "image, side, reason",
    [
        (np.full((480, 640), 128, np.uint8), 20.0, "no candidate"),
        (np.zeros((480, 640), np.uint8), 20.0, "no candidate"),
        (np.full((480, 640), 128, np.uint8), math.nan, "expected_side_px"),
        (np.full((480, 640), 128, np.uint8), -3.0, "expected_side_px"),
        (np.full((480, 640), 128.0), 20.0, "uint8"),
        (np.zeros((3,), np.uint8), 20.0, "2-D"),
        ("not an image", 20.0, "2-D"),
    ],
)
def test_degenerate_inputs_give_not_detected_with_a_reason(image, side, reason):
    det = detect(image, side)
    assert not det.detected and reason in det.reason
    assert all(math.isnan(v) for v in det.u + det.n) and det.confidence == 0.0


def test_degenerate_poses_never_raise():
    scene = Scene(decoys=place_decoys(1, (0.0, 0.0), 4))
    cases = [
        camera_pose(0.0, 0.0, -2.0, 0.0, 0.0, 0.0),  # below the ground: sky only
        camera_pose(0.0, 0.0, math.nan, 0.0, 0.0, 0.0),
        camera_pose(0.0, 0.0, 5.0, 0.0, -80 * DEG, 0.0),  # horizon in view
        camera_pose(0.0, 0.0, 0.01, 0.0, 0.0, 0.0),  # on the ground: the target fills it all
    ]
    for R_c, O_c in cases:
        img = render(scene, R_c, O_c, (0.0, 0.0, 0.0, 0.0))
        det = detect(img, 20.0, R_vc=np.eye(3))
        assert isinstance(det, Detection)
    R_c, O_c = camera_pose(0.0, 0.0, 5.0, 0.0, 0.0, 0.0)
    img = render(scene, R_c, O_c, (0.0, 0.0, 0.0, 0.0))
    assert not detect(img, 20.0, R_vc=np.full((3, 3), math.nan)).detected
    noise = np.random.default_rng(0).integers(0, 256, (480, 640)).astype(np.uint8)
    assert isinstance(detect(noise, 10.0), Detection)


def test_level_rotation_is_the_virtual_rotation():
    R_c, _ = camera_pose(1.0, 2.0, 8.0, 0.2, -0.15, 0.7)
    np.testing.assert_allclose(level_rotation(R_c, 0.7), virtual_rotation(0.2, -0.15), atol=1e-12)
