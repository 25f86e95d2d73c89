"""The truths the visual estimates are compared with (quadtrack.mission.truths) and the
paper's figure numbers of a run (quadtrack.mission.figures.figure_names)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fmus.camera import CameraModel
from quadtrack.mission.figures import figure_names
from quadtrack.mission.spec import MissionSpec
from quadtrack.mission.truths import optical_centre, vision_truths
from quadtrack.project import load

MOUNT = (0.03, -0.02, -0.05)
COLUMNS = (
    *(f"uav.{name}" for name in ("x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi")),
    *(f"target.{name}" for name in ("xt", "yt", "vxt", "vyt")),
    "vision.z_d",
)


def coning(t):
    """A UAV moving at (1, -0.5, 0.2) m/s, tilted by 0.3 rad about an axis turning at 2 rad/s
    (phi = 0.3 cos 2t, theta = 0.3 sin 2t) and yawing at 0.4 rad/s; a target at rest."""
    result = np.zeros(t.size, dtype=[("time", float)] + [(name, float) for name in COLUMNS])
    result["time"] = t
    result["uav.x"], result["uav.y"], result["uav.z"] = 1.0 * t, -0.5 * t, 20.0 + 0.2 * t
    result["uav.vx"], result["uav.vy"], result["uav.vz"] = 1.0, -0.5, 0.2
    result["uav.phi"], result["uav.theta"] = 0.3 * np.cos(2 * t), 0.3 * np.sin(2 * t)
    result["uav.psi"] = 0.4 * t
    result["target.xt"], result["target.yt"] = 3.0, 4.0
    result["vision.z_d"] = 15.0
    return result


def test_the_optical_centre_is_the_cameras():
    """Against the Camera model's own pose (a second implementation of O_c = p + R m)."""
    result = coning(np.linspace(0.0, 2.0, 21))
    spec = MissionSpec(camera_mount=MOUNT)
    centre = optical_centre(result, spec)
    cam_x, cam_y, cam_z = MOUNT
    for row, expected in zip(result, centre):
        camera = CameraModel(cam_x=cam_x, cam_y=cam_y, cam_z=cam_z)
        camera.initialize()
        for name in ("x", "y", "z", "phi", "theta", "psi"):
            setattr(camera, name, float(row[f"uav.{name}"]))
        assert camera.pose()[1] == pytest.approx(tuple(expected), abs=1e-12)


def test_rate_truths_are_the_optical_centres_velocity():
    """dex, dey, dez against the analytic derivative of O_c (central differences of the exact
    O_c at 1e-6 s): the lever arm's rotation is in the truth, up to the 0.01 s grid's error."""
    t = np.arange(0.0, 3.0, 0.01)
    spec = MissionSpec(camera_mount=MOUNT)
    truths = vision_truths(coning(t), spec)
    h = 1e-6
    velocity = (optical_centre(coning(t + h), spec) - optical_centre(coning(t - h), spec)) / (2 * h)
    inner = slice(1, -1)
    assert np.allclose(truths["dex"][inner], -velocity[inner, 0], atol=2e-4)
    assert np.allclose(truths["dey"][inner], -velocity[inner, 1], atol=2e-4)
    assert np.allclose(truths["dez"][inner], -velocity[inner, 2], atol=2e-4)
    # the lever arm matters: the centre of mass's velocity is off by |m| omega ~ 1 cm/s
    assert np.max(np.abs(truths["dex"] + 1.0)) > 5e-3
    centre = optical_centre(coning(t), spec)
    assert np.array_equal(truths["ex"], 3.0 - centre[:, 0])
    assert np.array_equal(truths["z_rel"], centre[:, 2])
    assert np.array_equal(truths["ez"], 15.0 - centre[:, 2])


def test_estimates_at_the_centre_of_mass_have_centre_of_mass_truths():
    result = coning(np.linspace(0.0, 1.0, 11))
    truths = vision_truths(result, MissionSpec(camera_mount=MOUNT, estimates_at_com=True))
    assert np.array_equal(truths["ex"], 3.0 - result["uav.x"])
    assert np.array_equal(truths["z_rel"], result["uav.z"])
    assert np.allclose(truths["dey"], 0.5, atol=1e-9)


@pytest.mark.parametrize(
    "config, visual, vertical",
    [
        ("configs/paper.yaml", "fig08_visual_errors.png", "fig10_vertical_distance.png"),
        ("configs/paper_sign.yaml", "fig07_visual_errors.png", "fig09_vertical_distance.png"),
    ],
)
def test_figures_are_numbered_as_the_paper_numbers_them(config, visual, vertical):
    """Fig. 7 and 9: the sign-function run; Fig. 8 and 10: the saturation run."""
    spec = load(config).sections["mission"]
    names = figure_names(spec)
    assert visual in names and vertical in names
    assert {"fig11_flight_3d.png", "fig14_translation.png"} <= set(names)
    assert spec.camera_mount == (0.0, 0.0, -0.05) and not spec.estimates_at_com
    assert math.isclose(spec.frame_rate, 30.0)
