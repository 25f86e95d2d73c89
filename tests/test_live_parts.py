"""The live view's parts that need no server: the truths a page gets block by block, the
camera image rendered from a recorded row, the hub's messages and report.html's data."""

from __future__ import annotations

import json
import re
import struct

import numpy as np

from fmus.camera import CameraModel
from quadtrack.live.camera import CameraImages, describe
from quadtrack.live.hub import ROWS_HEADER, rows_message
from quadtrack.live.mission import DRAWN, MissionView
from quadtrack.live.report import report_html
from quadtrack.mission.spec import MissionSpec
from quadtrack.mission.truths import vision_truths


def mission_rows(n: int = 400) -> tuple[list[str], np.ndarray]:
    """A recording with every column the page draws: a UAV circling a walking target."""
    spec = MissionSpec()
    names = ["time"] + sorted({spec.column(r, c) for r, cs in DRAWN.items() for c in cs})
    rng = np.random.default_rng(3)
    t = np.arange(n) * 0.01
    data = {n_: rng.normal(size=n) * 0.01 for n_ in names}
    data["time"] = t
    data["uav.x"], data["uav.y"], data["uav.z"] = 8 + 3 * np.cos(t), 7 + 3 * np.sin(t), 20 + 0 * t
    data["target.xt"], data["target.yt"] = 10 + 1.2 * t, 8 + 0 * t
    data["target.vxt"], data["target.vyt"] = 1.2 + 0 * t, 0 * t
    data["guidance.phase"] = np.where(t > 2, 2.0, 1.0)
    return names, np.column_stack([data[n_] for n_ in names])


def test_the_truths_block_by_block_are_the_whole_runs():
    names, rows = mission_rows()
    view = MissionView.of(names, MissionSpec().as_dict())
    assert view is not None and view.derived[-1] == "truth.horizontal"
    blocks = [view.extend(rows[i : i + 37]) for i in range(0, len(rows), 37)]
    extended = np.vstack(blocks)
    whole = vision_truths(np.rec.fromarrays(rows.T, names=names), MissionSpec())
    column = {name: len(names) + i for i, name in enumerate(view.derived)}
    for name in ("ex", "ey", "ez"):  # positions: exact
        assert np.array_equal(extended[:, column[f"truth.{name}"]], whole[name])
    # rates: differentiated across the seams with the rows before; a block's last row is
    # differentiated one-sided (its next row is not there yet)
    last = np.zeros(len(rows), dtype=bool)
    last[36::37] = True
    for name in ("dex", "dey", "dez"):
        got = extended[:, column[f"truth.{name}"]]
        assert np.allclose(got[~last], whole[name][~last], rtol=0, atol=1e-9)
        assert not np.allclose(got[last], whole[name][last], rtol=0, atol=1e-9)
    horizontal = np.hypot(rows[:, names.index("uav.x")] - rows[:, names.index("target.xt")],
                          rows[:, names.index("uav.y")] - rows[:, names.index("target.yt")])
    assert np.array_equal(extended[:, column["truth.horizontal"]], horizontal)


def test_a_recording_without_what_the_page_draws_has_no_mission_view():
    names, _rows = mission_rows()
    assert MissionView.of(names, None) is None
    assert MissionView.of([n for n in names if n != "guidance.phase"], {}) is None


def test_the_page_gets_the_guidances_reference_when_it_is_recorded():
    # the top view's search circle is the one the reference flew (draw.js searchRadius)
    names, _rows = mission_rows()
    view = MissionView.of(names, MissionSpec().as_dict())
    assert "guidance.x_ref" not in view.page({})["columns"]
    names += ["guidance.x_ref", "guidance.y_ref"]
    columns = MissionView.of(names, MissionSpec().as_dict()).page({})["columns"]
    assert columns["guidance.x_ref"] == "guidance.x_ref" and "guidance.y_ref" in columns


def test_the_camera_image_of_a_row_is_the_cameras():
    values = {"render": 1, "scene_seed": 7, "decoys": 3, "image_noise": 2.0}
    pose = {"uav.x": 8.0, "uav.y": 7.0, "uav.z": 12.0, "uav.phi": 0.02, "uav.theta": -0.01,
            "uav.psi": 0.4, "target.xt": 8.5, "target.yt": 7.3, "target.zt": 0.0,
            "target.psit": 0.3, "camera.frame": 41.0, "camera.scene_xt0": 8.2,
            "camera.scene_yt0": 7.1, "camera.scene_psit0": 0.1}  # fmt: skip
    names = ["time", *pose]
    row = np.array([1.36, *pose.values()])
    images = CameraImages.of(names, MissionSpec().as_dict(), values)
    assert images is not None
    # the Camera itself, its decoys placed around the anchor, at the row's pose
    camera = CameraModel(**values)
    camera.initialize()
    for name in ("xt", "yt", "psit"):
        camera.set(name, pose[f"camera.scene_{name}0"])
    camera.place_decoys()
    for key, value in pose.items():
        component, name = key.split(".")
        if component in ("uav", "target"):
            camera.set(name, value)
    assert np.array_equal(images.image(row), camera.image(41))
    moved = row.copy()
    moved[names.index("uav.x")] += 0.5
    assert not np.array_equal(images.image(moved), images.image(row))
    assert images.jpeg(row)[:2] == b"\xff\xd8"  # a JPEG
    assert describe(values) == {"width": 640, "height": 480, "renders": True}
    assert CameraImages.of(names, MissionSpec().as_dict(), {"render": 0}) is None


def test_rows_go_to_the_browser_as_little_endian_float64():
    block = np.array([[0.0, 1.5, np.nan], [0.01, -2.0, 3.0]])
    message = rows_message(block)
    tag, rows, columns = ROWS_HEADER.unpack_from(message)
    assert (tag, rows, columns) == (1, 2, 3) and ROWS_HEADER.size == 16
    values = struct.unpack_from("<6d", message, 16)
    assert values[1] == 1.5 and np.isnan(values[2]) and values[5] == 3.0


def test_the_reports_data_is_inline_and_thinned():
    names, rows = mission_rows(9000)
    result = np.rec.fromarrays(rows.T, names=names)
    text = report_html(result, MissionSpec(), {"t_lock": None, "control_effort": 12.5}, "x")
    assert "<script src" not in text and "<link rel=\"stylesheet\"" not in text
    data = json.loads(re.search(r'id="run-data">(.*?)</script>', text, re.S).group(1))
    assert data["names"][: len(names)] == names and "truth.ex" in data["names"]
    times = data["columns"][0]
    assert len(times) <= 3001 and times[0] == 0.0 and times[-1] == rows[-1, 0]
    assert "12.5" in text and "<td class='v'>-</td>" in text  # NaN metrics as "-"
