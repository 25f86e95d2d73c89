"""The detector's robustness without the renderer's truth: the seeds' trimmed means
and ground ring, the impulse filter, the edge-sharpness and texture terms of the model, a
faint target on textured ground, texture alone, and the coded target's identity rules (a code
that cannot be read is followed while tracking, never acquired), as pure functions and through
the Camera FMU."""

from __future__ import annotations

import math

import numpy as np

from estimators.imaging.decoys import Decoy
from estimators.imaging.detector import Detection, detect, level_rotation
from estimators.imaging.matching import model_score
from estimators.imaging.scene import (
    Scene,
    camera_pose,
    project_points,
    random_view,
    render,
    target_vertices,
)
from estimators.imaging.segmentation import despeckle, ring_mean, sample_means, seeds
from estimators.parameters import CameraIntrinsics
from quadtrack import simulate_single

CAM = CameraIntrinsics()


def rms_to_truth(det, uu, nn):
    du, dn = np.array(det.u), np.array(det.n)
    return min(math.sqrt(np.mean((np.roll(du, -k) - uu) ** 2 + (np.roll(dn, -k) - nn) ** 2))
               for k in range(4))  # fmt: skip


def sweep(scene, frames, seed, present=True, heights=(4.0, 25.0)):
    """(frames detected on the target, frames detected elsewhere, RMS of the right ones)."""
    rng = np.random.default_rng(seed)
    hits, elsewhere, errors = 0, 0, []
    for k in range(frames):
        _, R_c, O_c, target, uu, nn = random_view(rng, heights=heights, cam=CAM)
        if not present:
            target = (target[0] + 1000.0, *target[1:])
        img = render(scene, R_c, O_c, target, CAM, k)
        det = detect(img, CAM.fu * 0.4 / O_c[2], R_vc=level_rotation(R_c))
        if det.detected and present and rms_to_truth(det, uu, nn) < 3.0:
            hits += 1
            errors.append(rms_to_truth(det, uu, nn))
        elif det.detected:
            elsewhere += 1
    return hits, elsewhere, math.sqrt(np.mean(np.square(errors))) if errors else math.nan


# -- the seeds' grid ---------------------------------------------------------------------------


def test_trimmed_means_are_the_middle_two_of_four_and_ignore_one_impulse():
    rng = np.random.default_rng(1)
    img = rng.integers(0, 256, (41, 53)).astype(np.uint8)
    for step in (2, 3, 5):
        got = sample_means(img, step)
        o = (step - 1) // 2
        want = [[np.sort(img[i * step + o : i * step + o + 2, j * step + o : j * step + o + 2],
                         axis=None)[1:3].mean() for j in range(53 // step)]
                for i in range(41 // step)]  # fmt: skip
        np.testing.assert_array_equal(got, np.array(want, dtype=np.float32))
    flat = np.full((8, 8), 120, np.uint8)
    flat[4, 5] = 0  # pepper in the block of cell (2, 2)
    flat[1, 0] = 255  # salt in the block of cell (0, 0)
    assert np.all(sample_means(flat, 2) == 120.0)


def test_the_ground_ring_is_the_mean_of_the_cells_at_that_distance():
    rng = np.random.default_rng(2)
    grid = rng.uniform(0, 255, (30, 40)).astype(np.float32)
    ring = ring_mean(grid, 3)
    for i, j in ((10, 10), (15, 22), (20, 30)):
        cells = [grid[i + a, j + b] for a in range(-3, 4) for b in range(-3, 4)
                 if max(abs(a), abs(b)) == 3]  # fmt: skip
        assert ring[i, j] == np.float32(np.mean(cells)) or abs(ring[i, j] - np.mean(cells)) < 1e-3


def test_the_target_is_the_first_seed_next_to_a_wider_dip_of_the_ground():
    """A dip of the ground wider than the target, darker than it, and the target: the dip's
    ring lies inside the dip (low contrast), the target has ground all around it."""
    v, u = np.mgrid[0:240, 0:320]
    img = 150.0 - 60.0 * np.exp(-((u - 80.0) ** 2 + (v - 120.0) ** 2) / (2 * 30.0**2))
    img[110:130, 230:250] = 100.0  # the target, 20 px, 50 below the ground
    _, found = seeds(np.rint(img).astype(np.uint8), 20.0, 15.0, 26.0)
    assert found and math.hypot(found[0][0] - 120, found[0][1] - 240) < 8
    # the ground of a seed is the ground just around it: a target on a dark patch has the
    # patch's contrast, not the far background's
    patch = np.full((240, 320), 150, np.uint8)
    patch[60:180, 100:220] = 125
    patch[110:130, 150:170] = 100
    _, found = seeds(patch, 20.0, 15.0, 26.0)
    assert math.hypot(found[0][0] - 120, found[0][1] - 160) < 8
    assert abs(found[0][3] - 125.0) < 2.0 and abs(found[0][4] - 25.0) < 2.0


# -- impulses, sharpness, texture --------------------------------------------------------------


def test_impulses_are_replaced_by_their_median_and_edges_kept():
    img = np.full((40, 40), 140, np.uint8)
    img[10:30, 10:30] = 70
    clean = img.copy()
    img[5, 5], img[20, 20], img[9, 15], img[30, 12] = 255, 0, 0, 255
    out = despeckle(img)
    np.testing.assert_array_equal(out, clean)
    dark = np.full((40, 40), 140, np.uint8)
    dark[10:30, 10:30] = 0  # a saturated target: no impulse
    np.testing.assert_array_equal(despeckle(dark), dark)


def test_salt_and_pepper_of_one_percent_is_filtered():
    hits, elsewhere, rms = sweep(Scene(salt_pepper=0.01), 30, seed=31)
    assert hits >= 28 and elsewhere == 0 and rms < 0.3


def test_a_blurred_blob_scores_low_and_a_dip_of_the_texture_too():
    """The same square quadrilateral: sharp edges (a spread of 0.6 px) against the edges of a
    dip of the ground (4 px), and a contrast of 3 against 1.2 texture spreads."""
    corners = np.array([(330.0, 250.0), (310.0, 250.0), (310.0, 230.0), (330.0, 230.0)])
    kw = dict(expected_side_px=20.0, R_vc=np.eye(3), cam=CAM, area_px=400.0)
    sharp = model_score(corners, edge_spread=0.6, contrast=70.0, texture=6.0, **kw)
    assert sharp > 0.9
    assert model_score(corners, edge_spread=4.0, contrast=70.0, texture=6.0, **kw) < 0.1
    assert model_score(corners, edge_spread=0.6, contrast=7.0, texture=6.0, **kw) < 0.3


def test_texture_alone_is_not_a_target():
    for scene, seed in ((Scene(), 32), (Scene(texture_std=25.0), 33)):
        _, elsewhere, _ = sweep(scene, 30, seed=seed, present=False)
        assert elsewhere == 0


def test_a_faint_target_on_textured_ground_is_found():
    """Contrast -25 on the default texture (std 12): the threshold and the tolerances come
    from the contrast measured around each seed."""
    hits, elsewhere, rms = sweep(Scene(contrast=-25.0), 40, seed=34)
    assert hits >= 31 and elsewhere == 0 and rms < 0.5


# -- the coded target's identity ---------------------------------------------------------------


def _coded_view(height: float):
    R_c, O_c = camera_pose(0.0, 0.0, height, 0.02, -0.03, 0.4)
    target = (0.6, -0.3, 0.0, 0.9)
    uu, nn, _ = project_points(R_c, O_c, target_vertices(target, 0.2), CAM)
    return R_c, O_c, target, uu, nn


def test_an_unreadable_code_is_followed_while_tracking_never_acquired(monkeypatch):
    """A code too small to be read (here: the smallest readable cell raised to 100 px, so
    that the coded target at 12 m has its outline alone): without a previous detection the
    target is not taken on its outline; with the previous detection next to it, it is
    followed; far from it, not."""
    import estimators.imaging.matching as matching

    monkeypatch.setattr(matching, "MIN_CELL_PX", 100.0)
    R_c, O_c, target, uu, nn = _coded_view(12.0)
    img = render(Scene(code_id=1), R_c, O_c, target, CAM, 0)
    side = CAM.fu * 0.4 / O_c[2]
    first = detect(img, side, R_vc=level_rotation(R_c), code_id=1)
    assert not first.detected and "no guess" in first.reason
    near = Detection(True, tuple(uu + 0.8), tuple(nn - 0.5), 0.9)
    tracked = detect(img, side, R_vc=level_rotation(R_c), code_id=1, previous=near)
    assert tracked.detected and rms_to_truth(tracked, uu, nn) < 0.5
    far = Detection(True, tuple(uu + 6 * side), tuple(nn), 0.9)
    assert not detect(img, side, R_vc=level_rotation(R_c), code_id=1, previous=far).detected


def test_a_readable_code_of_another_object_is_never_taken_even_when_tracked():
    R_c, O_c, target, uu, nn = _coded_view(10.0)
    twin = Decoy("rect", target[0], target[1], target[3], 0.2, 0.2, -70.0, code=3)
    img = render(Scene(code_id=1, decoys=(twin,)), R_c, O_c, (500.0, 0.0, 0.0, 0.0), CAM, 0)
    previous = Detection(True, tuple(uu), tuple(nn), 0.9)
    det = detect(img, CAM.fu * 0.4 / O_c[2], R_vc=level_rotation(R_c), code_id=1,
                 previous=previous)  # fmt: skip
    assert not det.detected


def test_through_fmi_the_coded_target_is_kept_and_its_twin_never_taken(fmu):
    """The Camera FMU renders the coded target and a twin (another code, identical outline)
    0.8 m ahead on its start heading, descending from 14 m to 6 m: every detection is the
    target's (within a pixel of the exact projection, render 0)."""
    path = fmu("Camera")

    def pose(t):
        return dict(x=0.1, y=0.0, z=14.0 - 8.0 * t, phi=0.03, theta=-0.02, psi=0.2,
                    xt=0.2 + 0.3 * t, yt=0.1, zt=0.0, psit=0.0)  # fmt: skip

    names = ["detected", "u1", "u2", "u3", "u4", "n1", "n2", "n3", "n4"]
    common = dict(stop_time=1.0, step=1.0 / 30.0, inputs=pose, outputs=names)
    exact = simulate_single(path, **common)
    coded = simulate_single(path, start_values={"render": 1, "target_code": 0, "twins": 1,
                                                "twin_path_length": 1.6}, **common)  # fmt: skip
    assert coded["detected"].mean() > 0.9
    for k in np.flatnonzero(coded["detected"]):
        u = np.array([coded[f"u{i}"][k] for i in range(1, 5)])
        n = np.array([coded[f"n{i}"][k] for i in range(1, 5)])
        eu = np.array([exact[f"u{i}"][k] for i in range(1, 5)])
        en = np.array([exact[f"n{i}"][k] for i in range(1, 5)])
        err = min(np.max(np.hypot(np.roll(u, -j) - eu, np.roll(n, -j) - en)) for j in range(4))
        assert err < 1.0


# -- tracking ----------------------------------------------------------------------------------


def test_a_target_merged_with_a_neighbour_of_its_grey_is_followed_from_its_last_corners():
    """A dark rectangle as dark as the target touches one of its sides: their component is
    one (no square), so a first acquisition fails; while tracking, the corner fit started on
    the previous detection's corners finds the target's sides."""
    R_c, O_c = camera_pose(0.0, 0.0, 8.0, 0.02, -0.01, 0.3)
    target = (0.3, 0.1, 0.0, 0.3)
    c, s = math.cos(0.3), math.sin(0.3)
    rect = Decoy("rect", 0.3 + 0.48 * c, 0.1 + 0.48 * s, 0.3, 0.3, 0.15, -70.0)
    img = render(Scene(decoys=(rect,)), R_c, O_c, target, CAM, 0)
    uu, nn, _ = project_points(R_c, O_c, target_vertices(target, 0.2), CAM)
    side = CAM.fu * 0.4 / O_c[2]
    assert not detect(img, side, R_vc=level_rotation(R_c)).detected
    previous = Detection(True, tuple(uu + 1.0), tuple(nn - 0.7), 0.9)
    tracked = detect(img, side, R_vc=level_rotation(R_c), previous=previous)
    assert tracked.detected and rms_to_truth(tracked, uu, nn) < 0.2


def test_the_sensor_extrapolates_the_last_two_detections():
    from fmus.parts.image_sensor import MAX_GAP, ImageSensor, RenderParameters

    sensor = ImageSensor(RenderParameters(render=1), CAM, Scene())
    a = Detection(True, (10.0, 20.0, 20.0, 10.0), (10.0, 10.0, 20.0, 20.0), 0.9)
    b = Detection(True, (13.0, 23.0, 23.0, 13.0), (9.0, 9.0, 19.0, 19.0), 0.9)
    sensor.previous, sensor.history = b, [(4, a), (5, b)]
    ahead = sensor.predicted(7)  # two frames on at (+3, -1) px per frame
    np.testing.assert_allclose(ahead.u, np.array(b.u) + 6.0)
    np.testing.assert_allclose(ahead.n, np.array(b.n) - 2.0)
    assert sensor.predicted(5 + MAX_GAP + 1) is b  # too old to extrapolate
