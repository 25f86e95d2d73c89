"""configs/paper_manoeuvre*.yaml (the realistic suite of paper.yaml) through the FMUs,
shortened: an evasive target chased with the manoeuvre-adaptive tracker and with the one
filter, on the same target path (the jinks are scripted: the same whatever the UAV does).

Tracking is forced at 14 s, during the climb, with the target in view (as tests/test_mission.py
does): a walker going east at 0.8 m/s that starts jinking at 14 s."""

import numpy as np
import pytest

from quadtrack import run
from quadtrack.mission.metrics import mission_metrics
from quadtrack.mission.spec import MissionSpec

SHORT = {
    "guidance.track_start_time": 14.0,
    "target.t_manoeuvre": 14.0,
    "target.turn_rate": 0.0,  # before t_manoeuvre the circle of motion 2: a straight line
    "target.xt0": -2.7,
    "target.yt0": 7.5,
    "target.psit0": 0.0,
    "target.speed": 0.8,
}


@pytest.fixture(scope="module")
def chases():
    """The same evasive target chased by the IMM (the config's) and by the one filter."""
    return {
        model: run("configs/paper_manoeuvre_evasive.yaml", stop=26.0,
                   set={**SHORT, "guidance.kf_target_model": model})  # fmt: skip
        for model in (1, 0)
    }


def _error(result):
    return np.hypot(result["uav.x"] - result["target.xt"], result["uav.y"] - result["target.yt"])


def test_the_target_path_is_the_same_whoever_chases_it(chases):
    imm, single = chases[1], chases[0]
    for name in ("target.xt", "target.yt", "target.vt", "target.wt"):
        assert np.array_equal(imm[name], single[name]), name
    assert np.ptp(imm["target.wt"][imm["time"] > 14.0]) > 0.9  # it jinks both ways


def test_the_imm_follows_the_jinks_closer_than_the_one_filter(chases):
    """From 6 s of tracking (the lock and the descent over, at 4.4 m), on the same jinks: the
    IMM's true horizontal error is lower (0.058 m RMS against 0.123 m), the target in view
    throughout and never lost."""
    late = chases[1]["time"] >= 20.0
    imm, single = _error(chases[1])[late], _error(chases[0])[late]
    rms = lambda e: float(np.sqrt(np.mean(e**2)))  # noqa: E731
    assert rms(imm) < 0.75 * rms(single), (rms(imm), rms(single))
    metrics = mission_metrics(chases[1], MissionSpec(settle=6.0))
    assert metrics["phases"] == [0, 1, 2] and metrics["losses"] == 0
    assert metrics["in_view_share"] == 1.0 and metrics["longest_loss"] == 0.0
