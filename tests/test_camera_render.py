"""The Camera with ``render: 1``: it renders its image and detects the target in it
(fmus/parts/image_sensor.py). Checked against the exact projection (``render: 0``) on the same
poses, as a pure model and through FMI, and for self-containment (numpy only)."""

import ast
import math

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from fmus.camera import CameraModel
from fmus.fmi.build import bundled_files
from fmus.model import ModelError
from fmus.parts.image_sensor import RenderParameters, decoy_layout, start_line
from quadtrack import simulate_single

PIXELS = [f"{c}{i}" for c in "un" for i in range(1, 5)]
FLAGS = ["vis1", "vis2", "vis3", "vis4", "visible", "detected"]
OUTPUTS = PIXELS + FLAGS + ["detection_confidence", "frame", "r_cca", "in_cca"]
NAMES = ("x", "y", "z", "phi", "theta", "psi", "xt", "yt", "zt", "psit")


def moving_pose(t):
    """A UAV descending from 12 m to 6 m over a target walking along x, a gentle sway; the
    target's heading stays within 45 deg of the camera's (the detector's first vertex is the
    projection's vertex 1)."""
    return dict(
        zip(
            NAMES,
            (
                0.2 * math.sin(2.0 * t),
                0.1,
                12.0 - 6.0 * t,
                0.05 * math.sin(3.0 * t),
                -0.04 * math.cos(2.0 * t),
                0.3 + 0.2 * t,
                0.3 + 1.2 * t,
                -0.2,
                0.0,
                0.5,
            ),
        )
    )


def outputs_of(model):
    return {name: getattr(model, name) for name in OUTPUTS}


@pytest.mark.parametrize("t", [0.0, 0.3, 0.6, 0.95])
def test_rendered_vertices_match_the_exact_projection(t):
    exact = CameraModel(**moving_pose(t))
    exact.initialize()
    rendered = CameraModel(render=1, scene_seed=3, **moving_pose(t))
    rendered.initialize()
    e, r = outputs_of(exact), outputs_of(rendered)
    assert r["detected"] and r["visible"] and e["visible"]
    error = np.hypot(*(np.array([r[p] - e[p] for p in PIXELS]).reshape(2, 4)))
    assert error.max() < 0.5  # px; docs/rendering.md: 0.11 px RMS with noise 2
    assert 0.5 < r["detection_confidence"] <= 1.0
    assert (r["r_cca"], r["in_cca"]) == (e["r_cca"], e["in_cca"])  # the coverage is geometric


def test_no_target_in_view_is_not_detected_and_holds_the_pixels():
    pose = {**moving_pose(0.0), "xt": 40.0}
    camera = CameraModel(render=1, **pose)
    camera.initialize()
    assert not camera.detected and not camera.visible and camera.detection_confidence < 0.3
    assert [camera.u1, camera.n1] == [camera.u0, camera.n0]
    assert not any((camera.vis1, camera.vis2, camera.vis3, camera.vis4))


def test_render_0_reports_its_projection_as_the_detection():
    camera = CameraModel(**moving_pose(0.5))
    camera.initialize()
    assert camera.detected == camera.visible is True and camera.detection_confidence == 1.0


def test_decoys_keep_clear_of_the_target_start_line():
    params = RenderParameters(render=1, scene_seed=7, decoys=3)
    decoys = decoy_layout(params, (13.86, 8.29, 1.787), 0.2)
    assert [d.kind for d in decoys] == ["rect", "rect", "disc"]
    line = np.array(start_line(13.86, 8.29, 1.787, 4.0))
    for d in decoys:
        assert 1.2 <= math.hypot(d.x - 13.86, d.y - 8.29) <= 3.0
        assert np.min(np.hypot(line[:, 0] - d.x, line[:, 1] - d.y)) >= 1.0
    camera = CameraModel(render=1, scene_seed=7, decoys=3)
    camera.initialize()  # in initialization the target inputs are still start values
    assert camera._sensor.scene.decoys == ()
    for name, value in (("xt", 13.86), ("yt", 8.29), ("psit", 1.787)):
        camera.set(name, value)
    camera.step(0.0, 0.001)  # the first step's input is the target's start pose
    assert camera._sensor.scene.decoys == decoys  # the Camera uses the same rule
    assert (camera.scene_xt0, camera.scene_yt0, camera.scene_psit0) == (13.86, 8.29, 1.787)


@pytest.mark.parametrize(
    "name, value",
    [("render", 2), ("contrast", 0.0), ("image_noise", -1.0), ("decoys", -1),
     ("min_confidence", 1.5), ("decoy_ring_max", 0.5)],
)  # fmt: skip
def test_bad_render_parameters_are_refused(name, value):
    with pytest.raises(ModelError, match=f"parameter {name}"):
        CameraModel(**{name: value}).initialize()


def test_through_fmi_render_1_against_render_0_on_the_same_poses(fmu):
    path = fmu("Camera")
    assert validate_fmu(str(path)) == []
    common = dict(stop_time=1.0, step=1.0 / 30.0, inputs=moving_pose, outputs=OUTPUTS)
    exact = simulate_single(path, **common)
    rendered = simulate_single(path, start_values={"render": 1, "decoys": 2}, **common)
    assert np.array_equal(rendered["frame"], exact["frame"])
    assert rendered["detected"].all() and rendered["visible"].all() and exact["visible"].all()
    du = np.array([rendered[p] - exact[p] for p in PIXELS])
    error = np.hypot(du[:4], du[4:])
    assert np.sqrt(np.mean(error**2)) < 0.3 and error.max() < 0.6  # px
    assert rendered["detection_confidence"].min() > 0.5


def test_the_camera_fmu_bundles_numpy_code_only():
    files = bundled_files("Camera")
    names = {p.name for p in files}
    assert {"scene.py", "detector.py", "image_sensor.py"} <= names
    assert not names & {"pipeline.py", "optic_flow.py"}  # the filterpy side stays out
    third_party = set()
    for path in files:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                third_party.update(a.name.split(".")[0] for a in node.names)
            elif isinstance(node, ast.ImportFrom) and not node.level:
                third_party.add(node.module.split(".")[0])
    allowed = {"numpy", "fmus", "estimators", "pythonfmu", "__future__"}
    import sys

    assert third_party - allowed - set(sys.stdlib_module_names) == set()


def _rendering_run(folder, values: dict, scene: dict | None = None):
    """A run folder of a hovering UAV above a static target with the camera ``values``
    (``scene``: the camera's values its run.json says, default ``values``); returns
    ``(result, camera, columns)``."""
    import json

    from orchestrator.engine.results import write_csv

    t = np.arange(0.0, 1.0, 0.01)
    camera = CameraModel(**values, **moving_pose(0.5))
    camera.initialize()
    columns = {"time": t}
    for name, value in moving_pose(0.5).items():
        role = "target" if name in ("xt", "yt", "zt", "psit") else "uav"
        columns[f"{role}.{name}"] = np.full_like(t, value)
    camera.step(0.0, 0.001)  # places the decoys
    for name in OUTPUTS + ["x_cca", "y_cca", "scene_xt0", "scene_yt0", "scene_psit0"]:
        columns[f"camera.{name}"] = np.full_like(t, float(getattr(camera, name)))
    columns["camera.frame"] = np.floor(t * 30.0 + 1e-6)
    columns["guidance.phase"] = np.full_like(t, 2.0)
    result = np.rec.fromarrays(list(columns.values()), names=list(columns))
    write_csv(folder / "result.csv", result)
    info = {"sections": {"mission": {}}, "component_values": {"camera": scene or values}}
    (folder / "run.json").write_text(json.dumps(info))
    return result, camera, columns


def test_animate_shows_the_rerendered_image_of_a_rendering_run(tmp_path):
    """A run folder of a hovering UAV above a static target, camera ``render: 1``: the GIF is
    written and its image panel is the Camera's image of the recorded pose."""
    from quadtrack.mission.animation import _Rerender
    from quadtrack.mission.figures import _Columns
    from quadtrack.mission.outputs import animate_run

    values = {"render": 1, "scene_seed": 3, "decoys": 2}
    result, camera, columns = _rendering_run(tmp_path, values)
    gif = animate_run(tmp_path, fps=5, speed=1.0)
    assert gif.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    rerender = _Rerender.of(_Columns(result), values)
    row = rerender.frame_row(50)
    assert np.array_equal(rerender.image(row), camera.image(int(columns["camera.frame"][row])))
    assert rerender.detected(row)
    vu, vn = rerender.virtual(row)
    assert len(vu) == 5 and np.all(np.isfinite(vu))


def test_a_rendered_window_is_pixel_for_pixel_the_whole_image():
    from estimators.imaging.scene import Scene, place_decoys, random_view, render

    rng = np.random.default_rng(5)
    for k in range(12):
        _, R_c, O_c, target, _, _ = random_view(rng, heights=(3.0, 25.0))
        scene = Scene(seed=k, decoys=place_decoys(k, centre=target[:2], count=4))
        whole = render(scene, R_c, O_c, target, frame_index=k)
        r0, c0 = int(rng.integers(-20, 400)), int(rng.integers(-20, 560))
        window = (r0, r0 + int(rng.integers(1, 200)), c0, c0 + int(rng.integers(1, 300)))
        part = render(scene, R_c, O_c, target, frame_index=k, window=window)
        rows = slice(max(window[0], 0), window[1])
        cols = slice(max(window[2], 0), window[3])
        assert np.array_equal(part[rows, cols], whole[rows, cols])


def test_the_region_of_interest_shortcut_gives_the_whole_image_detection(monkeypatch):
    """The sensor renders only the region around the last detection first; the outputs are
    those of rendering and searching the whole image every frame."""
    import fmus.parts.image_sensor as image_sensor

    def track(shortcut: bool):
        if not shortcut:
            monkeypatch.setattr(image_sensor, "search_box", lambda *args: None)
        camera = CameraModel(render=1, scene_seed=2, decoys=3, decoy_ring_min=0.6,
                             decoy_ring_max=1.5, decoy_clearance=0.5)  # fmt: skip
        camera.initialize()
        rows = []
        for k in range(30):
            for name, value in moving_pose(k / 30.0).items():
                camera.set(name, value)
            camera.step(k / 30.0 - 1.0 / 30.0, 1.0 / 30.0)
            rows.append([getattr(camera, name) for name in OUTPUTS])
        monkeypatch.undo()
        return np.array(rows, dtype=float), camera._sensor.windowed

    whole, none = track(False)
    windowed, count = track(True)
    assert none == 0 and count >= 25
    assert np.array_equal(whole, windowed)


@pytest.mark.parametrize(
    "scene, words",
    [
        ({"decoys": 1000000}, "parameter decoys = 1000000: expected 0 to 64"),
        ({"width": "wide"}, "invalid literal for int() with base 10: 'wide'"),
        ({"blur": -1.0}, "parameter blur = -1.0: expected 0 to 5 px"),
        ({"frame_rate": 0.0}, "parameter frame_rate = 0.0: expected a finite number > 0"),
    ],
)
def test_animate_of_a_run_json_with_an_invalid_scene_is_bad_input(tmp_path, capsys, scene,
                                                                  words):  # fmt: skip
    """A scene the Camera would refuse (run.json edited or corrupt): exit 2, one line naming
    run.json and what the Camera refuses; no GIF."""
    from quadtrack.cli import main

    values = {"render": 1, "scene_seed": 3}
    _rendering_run(tmp_path, values, {**values, **scene})
    assert main(["animate", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {tmp_path / 'run.json'}: component_values.camera: "), err
    assert words in err and err.endswith("(not a scene the Camera renders)"), err
    assert len(err.splitlines()) == 1
    assert not (tmp_path / "animation.gif").exists()
