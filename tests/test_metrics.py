"""The tracking metrics over the whole window after lock (quadtrack.mission.metrics,
docs/metrics.md) on a scripted recording whose every number is known: a lock, a loss that
the guidance answers with LOST and a short dropout in track, each with its error."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fmus.guidance import CROSS, LOST, TRACK
from quadtrack.mission.metrics import mission_metrics
from quadtrack.mission.spec import REQUIRED, MissionSpec

DT = 0.01


def scripted():
    """100 s at 100 Hz; tracking from 10 s; the error falls from 2 m (10 s) to 0.05 m (12 s),
    so the lock (< 0.3 m) is at 11.75 s; a loss from 40 s: LOST for 1.5 s (the error 1 m),
    the target out of view from 39.8 s to 41.5 s; a dropout of 0.3 s in track at 60 s (the
    error 0.2 m)."""
    t = np.round(np.arange(0.0, 100.0 + DT / 2, DT), 10)
    names = [f"{role}.{v}" for role, variables in REQUIRED.items() for v in variables]
    result = np.zeros(t.size, dtype=[("time", float)] + [(n, float) for n in names])
    result["time"] = t
    error = np.where(t < 12.0, np.clip(2.0 - 0.975 * (t - 10.0), 0.05, 2.0), 0.05)
    lost = (t >= 40.0) & (t < 41.5)
    dropout = (t >= 60.0) & (t < 60.3)
    error = np.where(lost, 1.0, np.where(dropout, 0.2, error))
    result["uav.x"], result["uav.z"], result["vision.z_d"] = error, 4.4, 4.4
    result["guidance.phase"] = np.where(t < 10.0, CROSS, np.where(lost, LOST, TRACK))
    result["camera.visible"] = ~(((t >= 39.8) & (t < 41.5)) | dropout)
    result["camera.frame"] = np.floor(t * 30.0)
    result["vision.valid"] = result["camera.visible"]
    return result


def test_the_windows_after_lock_and_settled_count_every_sample_lost_time_included():
    result = scripted()
    t, error = result["time"], result["uav.x"]
    metrics = mission_metrics(result, MissionSpec(settle=20.0))
    assert metrics["t_track"] == 10.0 and metrics["t_lock"] == pytest.approx(11.75)
    after_lock = t >= 11.75
    assert metrics["horizontal_error_rms_after_lock"] == pytest.approx(
        math.sqrt(np.mean(error[after_lock] ** 2)), rel=1e-12
    )
    assert metrics["horizontal_error_max_after_lock"] == 1.0  # the loss's error counts
    settled = t >= 30.0
    # closed form: 1.5 s at 1 m, 0.3 s at 0.2 m, the rest at 0.05 m, over 70 s of samples
    n = settled.sum()
    expected = math.sqrt((150 * 1.0 + 30 * 0.04 + (n - 180) * 0.0025) / n)
    assert metrics["horizontal_error_rms_settled"] == pytest.approx(expected, rel=1e-12)
    assert metrics["horizontal_error_max_settled"] == 1.0


def test_lost_time_losses_and_in_view_share_after_lock():
    """Two losses: 39.8-41.5 s (out of view from 39.8 s, LOST from 40 s: 1.7 s) and the 0.3 s
    dropout; in view the rest of the 88.25 s after lock."""
    metrics = mission_metrics(scripted(), MissionSpec(settle=20.0))
    assert metrics["losses"] == 2
    assert metrics["lost_time"] == pytest.approx(2.0, abs=1e-9)
    assert metrics["longest_loss"] == pytest.approx(1.7, abs=1e-9)
    window = scripted()["time"] >= 11.75
    assert metrics["in_view_share"] == pytest.approx(1.0 - 200 / window.sum())
    after_10_s = scripted()["time"] >= 20.0
    assert metrics["in_view_share_settled"] == pytest.approx(1.0 - 200 / after_10_s.sum())


def test_a_loss_that_lasts_to_the_end_and_a_run_that_never_locks():
    result = scripted()
    result["guidance.phase"][result["time"] >= 90.0] = LOST
    metrics = mission_metrics(result, MissionSpec())
    assert metrics["losses"] == 3 and metrics["longest_loss"] == pytest.approx(10.0)
    result["uav.x"] = 1.0  # never within the lock radius
    metrics = mission_metrics(result, MissionSpec())
    assert math.isnan(metrics["t_lock"]) and metrics["losses"] == 0
    assert math.isnan(metrics["lost_time"]) and math.isnan(metrics["longest_loss"])
    assert math.isnan(metrics["in_view_share"])


def test_chattering_per_axis_from_the_controllers_running_sums_over_the_tracking_window():
    """From t_track (10 s) to the end (100 s): the running sums' increase per second, per
    axis (what happened before tracking does not count); without the sums, the recorded
    torques' total variation, which a 1 kHz switching hides between samples."""
    result = scripted()
    t = result["time"]
    # a torque that switches +/-0.01 N m at 1 kHz: recorded at 100 Hz it looks constant
    result["controller.U2"] = 0.01
    rates = {"U2": 20.0, "U3": 5.0, "U4": 1.0}  # [N m/s] of variation from 10 s on
    names = [*result.dtype.names, *(f"controller.{u}_total_variation" for u in rates)]
    with_sums = np.zeros(t.size, dtype=[(n, float) for n in names])
    for name in result.dtype.names:
        with_sums[name] = result[name]
    for u, rate in rates.items():  # 7 N m of variation before tracking, not counted
        with_sums[f"controller.{u}_total_variation"] = 7.0 + rate * np.clip(t - 10.0, 0, None)
    metrics = mission_metrics(with_sums, MissionSpec())
    assert metrics["chattering_roll"] == pytest.approx(20.0, rel=1e-12)
    assert metrics["chattering_pitch"] == pytest.approx(5.0, rel=1e-12)
    assert metrics["chattering_yaw"] == pytest.approx(1.0, rel=1e-12)
    assert metrics["chattering_index"] == pytest.approx(26.0, rel=1e-12)
    recorded = mission_metrics(result, MissionSpec())
    assert recorded["chattering_roll"] == 0.0 and recorded["chattering_index"] == 0.0
    result["controller.U3"] = np.where(t >= 50.0, 0.9, 0.0)  # one step of 0.9 N m in 90 s
    assert mission_metrics(result, MissionSpec())["chattering_pitch"] == pytest.approx(0.01)
