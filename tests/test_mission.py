"""A short version of the paper's mission through all six FMUs: phases in order, errors shrink.

The full 120 s runs (configs/paper.yaml, search_and_track.yaml) are for the README and the
benchmarks; this one forces tracking at 14 s, during the climb, with the target in view.
"""

import math

import numpy as np
import pytest

from quadtrack import run
from quadtrack.mission.metrics import mission_metrics
from quadtrack.mission.spec import MissionSpec

SHORT = {
    "guidance.track_start_time": 14.0,
    "target.motion": 1,  # a straight walk east at 0.8 m/s, at (8.5, 7.5) when tracking starts
    "target.xt0": -2.7,
    "target.yt0": 7.5,
    "target.psit0": 0.0,
    "target.speed": 0.8,
}


@pytest.fixture(scope="module")
def short_run():
    return run("configs/paper.yaml", stop=24.0, set=SHORT)


def test_phases_in_order_and_tracking_starts_when_forced(short_run):
    phase = short_run["guidance.phase"]
    metrics = mission_metrics(short_run, MissionSpec(settle=5.0))
    assert metrics["phases"] == [0, 1, 2]
    assert metrics["t_track"] == pytest.approx(14.0, abs=0.011)
    assert np.all(short_run["vision.valid"][phase == 2][-500:] > 0.5)


def test_tracking_errors_shrink(short_run):
    t = short_run["time"]
    error = np.hypot(
        short_run["uav.x"] - short_run["target.xt"], short_run["uav.y"] - short_run["target.yt"]
    )
    start = error[np.searchsorted(t, 14.0)]
    end = error[t > 22.0]
    assert start > 0.5
    assert np.max(end) < 0.3 * start
    metrics = mission_metrics(short_run, MissionSpec(settle=5.0))
    assert metrics["in_view_share"] > 0.99
    assert metrics["vision_ex_error_rms"] < 0.05 and metrics["vision_ey_error_rms"] < 0.05
    assert math.isfinite(metrics["chattering_index"])


def test_same_config_and_seed_give_the_same_result(short_run):
    again = run("configs/paper.yaml", stop=3.0, set=SHORT)
    first = short_run[: len(again)]
    assert np.array_equal(first["time"], again["time"])
    for name in ("uav.x", "uav.z", "camera.u1", "vision.ex", "controller.U2"):
        assert np.array_equal(first[name], again[name]), name


def test_plot_compare_and_animate_from_a_run_folder(short_run, tmp_path, capsys):
    from orchestrator.engine.results import write_csv
    from quadtrack.cli import main
    from quadtrack.mission.figures import figure_names

    folder = tmp_path / "short"
    folder.mkdir()
    write_csv(folder / "result.csv", short_run)
    assert main(["plot", str(folder)]) == 0
    names = figure_names()  # no run.json: a saturation run's numbers (Fig. 8 and 10)
    assert "fig08_visual_errors.png" in names and "fig10_vertical_distance.png" in names
    for name in names:
        assert (folder / name).stat().st_size > 10_000, name
    metrics = (folder / "metrics.json").read_text()
    assert '"phases": [\n    0,\n    1,\n    2\n  ]' in metrics
    assert main(["compare", str(folder), str(folder), "--out", str(tmp_path / "cmp")]) == 0
    assert "chattering_index" in capsys.readouterr().out
    assert (tmp_path / "cmp" / "compare.png").stat().st_size > 10_000
    gif = tmp_path / "a.gif"
    assert main(["animate", str(folder), "--out", str(gif), "--fps", "2", "--speed", "8"]) == 0
    assert gif.read_bytes()[:6] in (b"GIF89a", b"GIF87a")


def test_the_metric_names_are_the_metrics(short_run):
    from quadtrack.mission.metrics import METRICS

    assert list(mission_metrics(short_run)) == list(METRICS)
