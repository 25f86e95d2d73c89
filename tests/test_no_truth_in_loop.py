"""No truth in the loop of configs/paper.yaml: every input of the onboard components (the
controller, the guidance, the vision estimator and the estimators they read: the attitude
estimator, the altimeter) comes from a sensor output of the plant, the camera's image, or
another onboard component; never from the plant's true state (``x y z vx vy vz phi theta psi
p q r``, nor the idealized truth-plus-white-noise ``imu_*`` and ``alt``), the target, or the
camera's coverage geometry (its true pose). Checked over the loaded system's connections, and
shown to fail on a copy of the config with one connection put back to the truth."""

from __future__ import annotations

from fnmatch import fnmatch
from pathlib import Path

import pytest

from quadtrack import load

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "configs" / "paper.yaml"
#: the components a real UAV computes with, by their names in configs/paper.yaml
ONBOARD = ("controller", "guidance", "vision", "ahrs", "altimeter")
#: what a real UAV measures: the plant's sensor outputs (docs/sensors.md; the GPS receiver)
#: and the camera's image (its features, their visibility, the frame and its exposure time)
SENSORS = {
    "uav": ("gyro_?", "acc_?", "mag_?", "baro_alt", "range", "range_valid", "gps_*"),
    "camera": ("u?", "n?", "visible", "frame", "exposure_time"),
}


def truth_inputs(system) -> list[str]:
    """The connections into an onboard component from anything but a sensor or another
    onboard component, as ``"source -> target"``."""
    found = []
    for connection in system.connections:
        source, target = connection.source, connection.target
        if target.component not in ONBOARD or source.component in ONBOARD:
            continue
        patterns = SENSORS.get(source.component, ())
        if not any(fnmatch(source.name, pattern) for pattern in patterns):
            found.append(f"{source.full} -> {target.full}")
    return found


def test_no_onboard_input_of_paper_yaml_comes_from_the_truth():
    system = load(PAPER)
    names = {c.name for c in system.components}
    assert set(ONBOARD) <= names
    into_onboard = [c for c in system.connections if c.target.component in ONBOARD]
    # the check has something to check: the loop's inputs, the sensors among their sources
    assert len(into_onboard) > 50
    assert {c.source.component for c in into_onboard} >= {"uav", "camera", "ahrs", "altimeter"}
    assert truth_inputs(system) == []


def test_the_idealized_config_has_truth_in_its_loop():
    """configs/paper_ideal.yaml is the paper's world: the check finds its truth inputs."""
    found = truth_inputs(load(ROOT / "configs" / "paper_ideal.yaml"))
    for expected in ("uav.imu_phi -> controller.phi", "uav.alt -> vision.alt",
                     "camera.r_cca -> guidance.r_cca"):  # fmt: skip
        assert expected in found


@pytest.mark.parametrize(
    "remove, add",
    [
        ("ahrs.phi -> controller.phi", "uav.imu_phi -> controller.phi"),
        ("ahrs.theta -> controller.theta", "uav.theta -> controller.theta"),
        ("ahrs.psi -> vision.psi", "uav.imu_psi -> vision.psi"),
        ("altimeter.alt -> guidance.z", "uav.z -> guidance.z"),
        ("uav.acc_x -> guidance.acc_x", "uav.imu_ax -> guidance.acc_x"),
        ("uav.range -> altimeter.range", "uav.alt -> altimeter.range"),
        ("guidance.nav_vx -> controller.vx", "target.vxt -> controller.vx"),
    ],
)
def test_a_connection_put_back_to_the_truth_is_found(tmp_path, remove, add):
    copy = tmp_path / "paper_with_truth.yaml"
    copy.write_text(
        f"extends: {PAPER}\nconnections:\n  remove: ['{remove}']\n  add: ['{add}']\n"
    )
    assert truth_inputs(load(copy)) == [add]


def test_an_input_from_the_cameras_coverage_geometry_is_found(tmp_path):
    copy = tmp_path / "paper_with_cca.yaml"
    copy.write_text(f"extends: {PAPER}\nconnections:\n  add: ['camera.r_cca -> guidance.r_cca']\n")
    assert truth_inputs(load(copy)) == ["camera.r_cca -> guidance.r_cca"]
