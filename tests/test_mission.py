"""A short version of the paper's mission through all six FMUs: phases in order, errors shrink.

The full 120 s runs (configs/paper.yaml, search_and_track.yaml) are for the README and the
benchmarks; this one forces tracking at 14 s, during the climb, with the target in view.
"""

import math

import numpy as np
import pytest

from quadtrack import run
from quadtrack.mission.metrics import mission_metrics
from quadtrack.mission.outputs import load_run
from quadtrack.mission.spec import MissionSpec
from tests.conftest import SHORT_MISSION as SHORT


@pytest.fixture(scope="module")
def short_run(short_mission):
    """The 24 s run of ``quadtrack run`` (tests/conftest.py), read back from its result.csv
    (written with 17 significant digits: the run's values to the bit)."""
    return load_run(short_mission)[0]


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
    # the realistic suite (configs/parts/realistic.yaml) while climbing through 10-20 m: the
    # attitude estimate's few mrad times the height, the 50 ms latency during the descent and
    # the calibration's error (0.081 / 0.05 m measured; the idealized sensors: below 0.01 m)
    assert metrics["vision_ex_error_rms"] < 0.12 and metrics["vision_ey_error_rms"] < 0.12
    assert math.isfinite(metrics["chattering_index"])


def test_same_config_and_seed_give_the_same_result(short_run):
    again = run("configs/paper.yaml", stop=3.0, set=SHORT)
    first = short_run[: len(again)]
    assert np.array_equal(first["time"], again["time"])
    for name in ("uav.x", "uav.z", "camera.u1", "vision.ex", "controller.U2"):
        assert np.array_equal(first[name], again[name]), name


def test_the_metric_names_are_the_metrics(short_run):
    from quadtrack.mission.metrics import METRICS

    assert list(mission_metrics(short_run)) == list(METRICS)
