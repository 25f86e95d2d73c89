"""System parameters (``parameters:``, orchestrator/config/parameters.py): one value per system
bound to the components' own parameters, checked whole, set by ``--set``, merged by
``extends`` and parts, reaching the FMUs through FMI; the paper configs bind the target's
half side and the camera mount."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml

from estimators.geometry import CAMERA_MOUNT, TARGET_HALF_SIDE
from orchestrator.errors import ValidationError
from orchestrator.simulation import run as core_run
from quadtrack import load, run
from quadtrack.cli import main

PAPER = str(Path(__file__).resolve().parents[1] / "configs" / "paper.yaml")


#: The camera's intrinsics, one value each for the Camera, the VisionEstimator and the guidance's
#: footprint (the realistic suite binds the Camera's calibrated copy, ``cal_*``).
INTRINSICS = {"camera_f", "camera_kx", "camera_ky", "camera_u0", "camera_n0", "camera_width",
              "camera_height"}  # fmt: skip


def values(system, name: str) -> dict:
    return dict(system.component(name).values)


def test_the_paper_configs_bind_the_half_side_and_the_mount_with_the_models_defaults():
    system = load(PAPER)
    found = {p.name: p for p in system.parameters}
    assert set(found) == {"target_half_side", "camera_mount_z", *INTRINSICS}
    half, mount = found["target_half_side"], found["camera_mount_z"]
    assert (half.value, half.unit) == (TARGET_HALF_SIDE, "m")
    assert (mount.value, mount.unit) == (CAMERA_MOUNT[2], "m")  # (start - 0) / -1 of vision's
    assert [b.target.full for b in half.bindings] == [
        "target.half_size", "camera.half_size", "vision.half_size"
    ]  # fmt: skip
    assert [(b.target.full, b.factor) for b in mount.bindings] == [
        ("camera.cam_z", 1.0), ("vision.cam_offset", -1.0), ("guidance.cam_z", 1.0)
    ]  # fmt: skip
    for name in ("target", "camera", "vision"):
        assert values(system, name)["half_size"] == TARGET_HALF_SIDE
    assert values(system, "camera")["cam_z"] == values(system, "guidance")["cam_z"] == \
        CAMERA_MOUNT[2]  # fmt: skip
    assert values(system, "vision")["cam_offset"] == -CAMERA_MOUNT[2]  # to the bit: 0.05


@pytest.mark.parametrize(
    "overrides",
    [["parameters.target_half_side=0.25", "parameters.camera_mount_z=-0.08"],
     {"parameters.target_half_side.value": 0.25, "parameters.camera_mount_z.value": -0.08}],
    ids=["short", "value"],
)  # fmt: skip
def test_set_reaches_every_bound_parameter(overrides):
    system = load(PAPER, overrides)
    for name in ("target", "camera", "vision"):
        assert values(system, name)["half_size"] == 0.25
    assert values(system, "camera")["cam_z"] == -0.08
    assert values(system, "vision")["cam_offset"] == 0.08


def test_extends_sets_a_value_and_keeps_the_bindings(tmp_path):
    (tmp_path / "bigger.yaml").write_text(
        f"extends: {PAPER}\nparameters:\n  target_half_side: 0.3\n"
    )
    system = load(tmp_path / "bigger.yaml")
    assert [values(system, n)["half_size"] for n in ("target", "camera", "vision")] == [0.3] * 3
    assert values(system, "vision")["cam_offset"] == -CAMERA_MOUNT[2]


def test_a_part_adds_a_system_parameter(tmp_path):
    """A part (extends: [base, part]) may declare its own system parameter."""
    (tmp_path / "part.yaml").write_text(
        "parameters:\n  frame_rate: {value: 25.0, bind: [camera.frame_rate]}\n"
    )
    (tmp_path / "sys.yaml").write_text(f"extends: [{PAPER}, part.yaml]\n")
    system = load(tmp_path / "sys.yaml")
    assert {p.name for p in system.parameters} == {"target_half_side", "camera_mount_z",
                                                   *INTRINSICS, "frame_rate"}  # fmt: skip
    assert values(system, "camera")["frame_rate"] == 25.0
    assert system.sections["mission"].frame_rate == 25.0  # the mission reads the component's


def test_the_bound_values_reach_the_fmus_through_fmi_to_the_analytic_image():
    """A level camera 5 m up over the target's centre: adjacent vertices 2 s apart are
    ``fu 2 s / (z + cam_z)`` pixels apart. The half side and the mount set as system
    parameters move both, through the Camera FMU, and the FMUs report the bound values."""
    config = {
        "experiment": {"stop": 0.04},
        "parameters": {
            "half": {"value": 0.3, "bind": ["camera.half_size"]},
            "mount": {"value": -0.1, "bind": ["camera.cam_z"]},
        },
        "components": {"camera": {"fmu": "Camera", "start": {"z": 5.0, "psi": 0.0}}},
        "record": {"variables": ["camera.u1", "camera.u2", "camera.half_size", "camera.cam_z"]},
    }
    result = run(config)
    assert result["camera.half_size"][-1] == 0.3 and result["camera.cam_z"][-1] == -0.1
    fu = 0.004 * 125000.0
    assert result["camera.u1"][-1] - result["camera.u2"][-1] == pytest.approx(
        fu * 2 * 0.3 / (5.0 - 0.1), rel=1e-12
    )


def test_factor_and_offset_bind_foreign_fmus_in_the_core(test_fmus):
    """The generic master alone: y = k u of two gains, k of the second bound with factor 10
    and offset 1."""
    gain = str(test_fmus["QttGain"])
    config = {
        "experiment": {"stop": 0.003},
        "parameters": {"k": {"value": 2.0, "bind": ["g1.k", {"to": "g2.k", "factor": 10.0,
                                                             "offset": 1.0}]}},
        "components": {"g1": {"fmu": gain, "start": {"u": 3.0}},
                       "g2": {"fmu": gain, "start": {"u": 3.0}}},
    }  # fmt: skip
    result = core_run(config)
    assert result["g1.y"][-1] == 6.0 and result["g2.y"][-1] == 63.0


def test_without_a_value_the_defaults_must_agree(test_fmus):
    """Both gains' k default to 1: with offset -9 and factor 10 the second brings 1 back too;
    with offset 1 it brings 0, and a value is required."""
    gain = str(test_fmus["QttGain"])

    def config(offset):
        return {
            "experiment": {"stop": 0.002},
            "parameters": {"k": {"bind": ["g1.k", {"to": "g2.k", "factor": 10.0,
                                                   "offset": offset}]}},
            "components": {"g1": {"fmu": gain}, "g2": {"fmu": gain}},
        }  # fmt: skip

    system = load(config(-9.0))
    assert system.parameters[0].value == 1.0 and dict(system.component("g2").values)["k"] == 1.0
    with pytest.raises(ValidationError) as info:
        load(config(1.0))
    assert "parameters.k.value: required: the bound parameters' defaults differ (g1.k 1.0, " \
           "g2.k 0.0)" in str(info.value)  # fmt: skip


def _problems(config, overrides=None) -> list[str]:
    with pytest.raises(ValidationError) as info:
        load(config, overrides)
    assert all("\n" not in p for p in info.value.problems)
    return info.value.problems


@pytest.mark.parametrize(
    "parameters, expected",
    [
        ({"2x": {"bind": ["camera.f"]}}, "parameters.2x: expected a name of letters"),
        ({"x": {"bind": []}}, "parameters.x.bind: expected a list of the parameters it sets"),
        ({"x": {"valeu": 1.0, "bind": ["camera.f"]}}, "parameters.x.valeu: unknown key "
         "(did you mean value?)"),
        ({"x": {"bind": ["camera.u1"]}}, "parameters.x.bind.0: expected a parameter; camera.u1 "
         "is"),
        ({"x": {"bind": ["camera.ff"]}}, "parameters.x.bind.0: component camera has no "
         "variable 'ff' (did you mean f?)"),
        ({"x": {"bind": ["camra.f"]}}, "parameters.x.bind.0: unknown component 'camra'"),
        ({"x": {"value": 1.0, "bind": ["camera.f", "camera.width"]}},
         "parameters.x.bind.1: type mismatch: camera.width is Integer, the system parameter "
         "Real"),
        ({"x": {"value": 2, "bind": [{"to": "camera.width", "factor": 2.0}]}},
         "factor/offset need a Real parameter, camera.width is Integer"),
        ({"x": {"value": 1.0, "unit": "px", "bind": ["camera.f"]}},
         "parameters.x.unit: unit mismatch: camera.f is in m, the system parameter in px"),
        ({"x": {"value": 1.0, "bind": ["camera.f", "camera.u0"]}},
         "parameters.x.bind.1: unit mismatch: camera.u0 is in px, the system parameter in m"),
        ({"x": {"value": "big", "bind": ["camera.f"]}}, "parameters.x.value: expected"),
        ({"x": {"bind": ["camera.f", "camera.half_size"]}}, "parameters.x.value: required: the "
         "bound parameters' defaults differ (camera.f 0.004, camera.half_size 0.2)"),
        ({"x": {"value": 1.0, "bind": ["camera.f"]}, "y": {"value": 1.0, "bind": ["camera.f"]}},
         "parameters.y.bind.0: camera.f is bound already (parameters.x.bind.0)"),
        ({"x": {"value": 1.0, "bind": [{"to": "camera.f", "factor": 0.0}]}},
         "expected a factor != 0"),
        ({"x": {"value": 1.0e10, "bind": ["camera.width"]}}, "parameters.x.value: expected"),
    ],
)  # fmt: skip
def test_every_problem_is_one_line_with_the_key(parameters, expected):
    config = {"experiment": {"stop": 0.01}, "parameters": parameters,
              "components": {"camera": {"fmu": "Camera"}}}  # fmt: skip
    problems = _problems(config)
    assert any(expected in p and p.startswith("<dict>: ") for p in problems), problems


def test_a_bound_parameter_set_directly_is_an_error_naming_both(tmp_path, capsys):
    problems = _problems(PAPER, ["camera.half_size=0.3"])
    assert problems == [
        "--set: components.camera.set.half_size: camera.half_size is set by the system "
        "parameter target_half_side (parameters.target_half_side.bind.1): set that (--set "
        "parameters.target_half_side=VALUE), or leave camera.half_size out of its bind"
    ]
    config = tmp_path / "own.yaml"
    config.write_text(f"extends: {PAPER}\ncomponents:\n  vision:\n    parameters:\n"
                      "      cam_offset: 0.06\n")  # fmt: skip
    code = main(["run", str(config), "--quiet", "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert f"error: {config}: components.vision.parameters.cam_offset: vision.cam_offset is set " \
           "by the system parameter camera_mount_z" in err  # fmt: skip


def test_an_unknown_system_parameter_in_set_suggests_the_name():
    problems = _problems(PAPER, ["parameters.target_halfside=0.3"])
    assert problems == ["--set: parameters.target_halfside: unknown system parameter "
                        "'target_halfside' (did you mean target_half_side?) (a config declares "
                        "its system parameters under parameters:)"]  # fmt: skip


def test_the_cli_sets_a_system_parameter_and_run_json_records_the_bound_values(tmp_path):
    out = tmp_path / "run"
    code = main(["run", PAPER, "--stop", "0.01", "--quiet", "--out", str(out),
                 "--set", "parameters.target_half_side=0.25"])  # fmt: skip
    assert code == 0
    info = yaml.safe_load((out / "run.json").read_text())  # JSON is YAML
    bound = {c: dict(v).get("half_size") for c, v in info["component_values"].items()}
    assert {c: v for c, v in bound.items() if v is not None} == {
        "target": 0.25, "camera": 0.25, "vision": 0.25}  # fmt: skip
    assert {"uav", "guidance", "controller"} <= set(bound)  # the others hold no half side
    assert info["resolved"]["parameters"]["target_half_side"]["value"] == 0.25
    assert math.isclose(dict(info["component_values"]["vision"])["cam_offset"], 0.05)


def test_a_campaign_varies_a_system_parameter_around_its_value(tmp_path):
    """``vary: {parameters.NAME: ...}`` draws around the system parameter's value, and the
    run's ``--set`` gives every bound parameter the drawn value."""
    from quadtrack.campaign.spec import load_campaign

    spec = tmp_path / "campaign.yaml"
    spec.write_text(yaml.safe_dump({
        "base": PAPER, "runs": 3, "seed": 5, "set": {"experiment.stop": 0.01},
        "vary": {"parameters.target_half_side": {"dist": "uniform", "relative": 0.1}},
        "grid": {"parameters.camera_mount_z": [-0.05, -0.1]},
    }))  # fmt: skip
    campaign = load_campaign(spec)
    for i in range(3):
        run_spec = campaign.run_spec(i)
        drawn = run_spec["params"]["parameters.target_half_side"]
        assert 0.2 * 0.9 <= drawn <= 0.2 * 1.1
        system = load(PAPER, run_spec["set"])
        assert [values(system, n)["half_size"] for n in ("target", "camera", "vision")] == [
            drawn
        ] * 3
        assert values(system, "vision")["cam_offset"] == -run_spec["params"][
            "parameters.camera_mount_z"
        ]
    spec.write_text(yaml.safe_dump({"base": PAPER, "vary": {"parameters.target_halfside": {
        "dist": "uniform", "relative": 0.1}}}))  # fmt: skip
    with pytest.raises(ValidationError) as info:
        load_campaign(spec)
    assert "vary.parameters.target_halfside: unknown system parameter 'target_halfside' (did " \
           "you mean target_half_side?)" in str(info.value)  # fmt: skip
