"""The detector on what a real UAV knows: an altimeter 20 % off, no contrast or blur given
(motion blur measured), the coded target against squares identical in outline, the
renderer's bounds, and the Camera's priors from its inputs (pure model and FMI)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from estimators.imaging.decoys import Decoy
from estimators.imaging.detector import detect, level_rotation
from estimators.imaging.effects import motion_kernel
from estimators.imaging.fiducial import FAMILY, MIN_DISTANCE, hamming, identify, rotate
from estimators.imaging.scene import Scene, check_scene, random_view, render
from estimators.parameters import CameraIntrinsics
from fmus.camera import CameraModel
from fmus.model import ModelError
from quadtrack import simulate_single

CAM = CameraIntrinsics()


def rms_to_truth(det, uu, nn):
    du, dn = np.array(det.u), np.array(det.n)
    return min(math.sqrt(np.mean((np.roll(du, -k) - uu) ** 2 + (np.roll(dn, -k) - nn) ** 2))
               for k in range(4))  # fmt: skip


def sweep(scene, frames, seed, prior=1.0, motion=0.0, code_id=-1):
    rng = np.random.default_rng(seed)
    hits, errors = 0, []
    for k in range(frames):
        _, R_c, O_c, target, uu, nn = random_view(rng, cam=CAM)
        a = rng.uniform(0.0, 2.0 * math.pi)
        img = render(scene, R_c, O_c, target, CAM, k, motion=(motion * math.cos(a),
                                                               motion * math.sin(a)))  # fmt: skip
        det = detect(img, prior * CAM.fu * 0.4 / O_c[2], R_vc=level_rotation(R_c),
                     code_id=code_id)  # fmt: skip
        if det.detected and rms_to_truth(det, uu, nn) < 3.0:
            hits += 1
            errors.append(rms_to_truth(det, uu, nn))
    return hits, math.sqrt(np.mean(np.square(errors)))


@pytest.mark.parametrize("prior", [0.8, 1.2])
def test_an_altimeter_20_percent_off_still_finds_the_target(prior):
    hits, rms = sweep(Scene(), 40, seed=21, prior=prior)
    assert hits >= 39 and rms < 0.2


def test_motion_blur_is_measured_not_told():
    kernel = motion_kernel(3.0, 4.0)
    assert sum(kernel.values()) == pytest.approx(1.0)
    first = sum(w * np.array(k) for k, w in kernel.items())
    np.testing.assert_allclose(first, 0.0, atol=1e-12)  # centred: edges widen, never move
    hits, rms = sweep(Scene(), 40, seed=22, motion=5.0)
    assert hits >= 36 and rms < 0.6


def test_the_code_family_is_separated_under_rotation():
    assert len(FAMILY) >= 6
    for i, a in enumerate(FAMILY):
        assert identify(rotate(a, 3)) == (i, 3, 0)
        assert identify(a ^ 1)[0] == i  # one wrong bit is corrected
        for b in FAMILY[i + 1 :]:
            assert min(hamming(a, rotate(b, k)) for k in range(4)) >= MIN_DISTANCE


def test_the_coded_target_is_told_from_its_identical_twins():
    """A coded target and a square identical in outline with another code, 1 to 2.5 m apart:
    the twin is never taken; alone in view it is refused by its code."""
    rng = np.random.default_rng(23)
    taken_twin, found = 0, 0
    for k in range(30):
        _, R_c, O_c, target, uu, nn = random_view(rng, heights=(4.0, 12.0), cam=CAM)
        a, r = rng.uniform(0, 2 * math.pi), rng.uniform(1.0, 2.5)
        twin = Decoy("rect", target[0] + r * math.cos(a), target[1] + r * math.sin(a),
                     rng.uniform(0, 3), 0.2, 0.2, -70.0, code=3)  # fmt: skip
        scene = Scene(code_id=1, decoys=(twin,))
        img = render(scene, R_c, O_c, target, CAM, k)
        det = detect(img, CAM.fu * 0.4 / O_c[2], R_vc=level_rotation(R_c), code_id=1)
        if det.detected:
            if rms_to_truth(det, uu, nn) < 3.0:
                found += 1
                assert det.code == 1
            else:
                taken_twin += 1
        alone = render(scene, R_c, O_c, (target[0] + 500.0, *target[1:]), CAM, k)
        lone = detect(alone, CAM.fu * 0.4 / O_c[2], R_vc=level_rotation(R_c), code_id=1)
        assert not lone.detected
    assert taken_twin == 0 and found >= 27


def test_scene_and_camera_bounds_name_the_parameter():
    assert check_scene(Scene()) == []
    names = {b[0] for b in check_scene(Scene(blur=9.0, salt_pepper=0.5, code_id=99))}
    assert {"blur", "salt_pepper", "code_id"} <= names
    for name, value in (("decoys", 100), ("exposure", 1.0), ("target_code", 12),
                        ("clutter", -1), ("prior_source", 2)):  # fmt: skip
        with pytest.raises(ModelError, match=f"parameter {name} = "):
            CameraModel(**{name: value}).initialize()


POSE = dict(x=0.2, y=0.1, z=9.0, phi=0.05, theta=-0.03, psi=0.4, xt=0.9, yt=-0.3, zt=0.0,
            psit=0.5)  # fmt: skip


def test_the_camera_detects_from_its_prior_inputs():
    """prior_source 1: the altimeter and the attitude estimate are inputs; 20 % wrong height
    still detects, and unconnected priors (zero height) refuse to guess."""
    good = CameraModel(render=1, prior_source=1, alt_prior=1.2 * 9.0, phi_prior=0.05,
                       theta_prior=-0.03, **POSE)  # fmt: skip
    good.initialize()
    assert good.detected
    truth = CameraModel(render=1, **POSE)
    truth.initialize()
    assert max(abs(getattr(good, f"u{i}") - getattr(truth, f"u{i}")) for i in range(1, 5)) < 0.3
    blind = CameraModel(render=1, prior_source=1, **POSE)  # alt_prior 0: no height known
    blind.initialize()
    assert not blind.detected


def test_through_fmi_the_priors_are_inputs(fmu):
    path = fmu("Camera")
    inputs = {**POSE, "alt_prior": 0.85 * 9.0, "phi_prior": 0.05, "theta_prior": -0.03}
    out = simulate_single(path, stop_time=0.2, step=1.0 / 30.0, inputs=lambda t: inputs,
                          start_values={"render": 1, "prior_source": 1},
                          outputs=["detected", "u1"])  # fmt: skip
    assert out["detected"].all()
