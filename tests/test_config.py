"""Config validation: each problem gives one clear line and exit status 2, before any FMU is
instantiated (orchestrator.config.checks)."""

from __future__ import annotations

import zipfile

import pytest
import yaml

from orchestrator.errors import ConfigError, ValidationError
from orchestrator.fmi.slave import Slave
from quadtrack import load
from quadtrack.cli import main
from tests.helpers.master_fmus import HERE


@pytest.fixture(autouse=True)
def no_instantiation(monkeypatch):
    """Validation must never instantiate an FMU: any attempt fails the test loudly."""

    def refuse(self):
        raise AssertionError(f"{self.name} instantiated during validation")

    monkeypatch.setattr(Slave, "instantiate", refuse)


def base(test_fmus) -> dict:
    return {
        "experiment": {"start": 0.0, "stop": 0.01, "step": 0.001},
        "components": {
            "src": {"fmu": str(test_fmus["QttIntegrator"]), "parameters": {"k": 1.0}},
            "gain": {"fmu": str(test_fmus["QttGain"]), "parameters": {"k": 2.0}},
        },
        "connections": ["src.y -> gain.u"],
    }


def cli(tmp_path, data, *extra, capsys=None, text=None):
    path = tmp_path / "system.yaml"
    path.write_text(text if text is not None else yaml.safe_dump(data, sort_keys=False))
    code = main(["run", str(path), "--quiet", "--out", str(tmp_path / "out"), *extra])
    err = capsys.readouterr().err
    return code, err, path


def expect(tmp_path, capsys, data, *fragments, extra=(), text=None):
    code, err, path = cli(tmp_path, data, *extra, capsys=capsys, text=text)
    assert code == 2, err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert lines and all(line.startswith("error: ") for line in lines), err
    for fragment in fragments:
        assert fragment in err, err
    assert not (tmp_path / "out").exists()  # nothing ran
    return err


def test_valid_config_loads(test_fmus):
    system = load(base(test_fmus))
    assert [c.name for c in system.components] == ["src", "gain"]
    assert system.experiment.ticks == 10
    assert system.connections[0].target.full == "gain.u"


def test_missing_file(tmp_path, capsys):
    code = main(["run", str(tmp_path / "nope.yaml"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and "nope.yaml: cannot read" in err and "Traceback" not in err


def test_yaml_syntax_error(tmp_path, capsys):
    err = expect(tmp_path, capsys, None, "YAML syntax error", "line 2", text="a: [1, 2\nb: 3\n")
    assert "system.yaml" in err


def test_unknown_key_did_you_mean(tmp_path, capsys, test_fmus):
    data = base(test_fmus)
    data["experiment"]["stpo"] = 1.0
    err = expect(tmp_path, capsys, data, "experiment.stpo: unknown key", "did you mean stop?")
    assert "system.yaml" in err


def test_unknown_component(tmp_path, capsys, test_fmus):
    data = base(test_fmus)
    data["connections"] = ["scr.y -> gain.u"]
    expect(tmp_path, capsys, data, "connections.0", "unknown component 'scr'", "did you mean src?")


def test_unknown_variable(tmp_path, capsys, test_fmus):
    data = base(test_fmus)
    data["connections"] = ["src.yy -> gain.u"]
    expect(tmp_path, capsys, data, "component src has no variable 'yy'", "did you mean y?")


def test_connection_into_an_output(tmp_path, capsys, test_fmus):
    data = base(test_fmus)
    data["connections"] = ["src.y -> gain.y"]
    expect(tmp_path, capsys, data, "gain.y is an output: expected an input as the target")


def test_connection_from_an_input(tmp_path, capsys, test_fmus):
    data = base(test_fmus)
    data["connections"] = ["src.u -> gain.u"]
    expect(tmp_path, capsys, data, "src.u is an input: expected an output as the source")


def test_type_mismatch(tmp_path, capsys, test_fmus):
    data = base(test_fmus)
    data["connections"] = ["src.count -> gain.u"]
    expect(tmp_path, capsys, data, "type mismatch: src.count is Integer, gain.u is Real")


def test_input_connected_twice(tmp_path, capsys, test_fmus):
    data = base(test_fmus)
    data["connections"] = ["src.y -> gain.u", "src.last_time -> gain.u"]
    expect(tmp_path, capsys, data, "connections.1", "input gain.u is already connected")


def test_parameter_set_on_an_output(tmp_path, capsys, test_fmus):
    data = base(test_fmus)
    data["components"]["gain"]["parameters"] = {"y": 1.0}
    expect(tmp_path, capsys, data, "components.gain.parameters.y", "expected a parameter", "output")


def test_set_on_an_output_from_the_command_line(tmp_path, capsys, test_fmus):
    expect(
        tmp_path,
        capsys,
        base(test_fmus),
        "components.gain.set.y",
        "--set",
        "output",
        extra=("--set", "gain.y=3"),
    )


@pytest.mark.parametrize("step", [0.0, -0.001])
def test_step_not_positive(tmp_path, capsys, test_fmus, step):
    data = base(test_fmus)
    data["experiment"]["step"] = step
    expect(tmp_path, capsys, data, "experiment.step: expected a number > 0")


def test_stop_not_after_start(tmp_path, capsys, test_fmus):
    data = base(test_fmus)
    data["experiment"].update(start=1.0, stop=1.0)
    expect(tmp_path, capsys, data, "experiment.stop: expected stop > start")


@pytest.mark.parametrize("multiple", [0, 1.5, "two"])
def test_multiple_not_a_positive_integer(tmp_path, capsys, test_fmus, multiple):
    data = base(test_fmus)
    data["components"]["gain"]["multiple"] = multiple
    expect(tmp_path, capsys, data, "components.gain.multiple: expected")


def test_not_fmi2_cosimulation(tmp_path, capsys, test_fmus):
    fmu = tmp_path / "me_only.fmu"
    xml = (HERE / "c" / "modelDescription.xml").read_text()
    xml = xml.replace("<CoSimulation ", "<ModelExchange ").replace(
        'canHandleVariableCommunicationStepSize="true"', ""
    )
    with zipfile.ZipFile(fmu, "w") as archive:
        archive.writestr("modelDescription.xml", xml)
    data = base(test_fmus)
    data["components"]["gain"]["fmu"] = str(fmu)
    expect(tmp_path, capsys, data, "components.gain.fmu", "not a co-simulation FMU")


def test_not_an_fmu_at_all(tmp_path, capsys, test_fmus):
    fmu = tmp_path / "junk.fmu"
    fmu.write_text("not a zip")
    data = base(test_fmus)
    data["components"]["gain"]["fmu"] = str(fmu)
    expect(tmp_path, capsys, data, "components.gain.fmu", "not a zip archive")


def test_unknown_model_name(tmp_path, capsys, test_fmus):
    data = base(test_fmus)
    data["components"]["gain"]["fmu"] = "Quadrotr"
    expect(tmp_path, capsys, data, "unknown model 'Quadrotr'", "did you mean Quadrotor?")


def test_every_problem_at_once(tmp_path, capsys, test_fmus):
    data = base(test_fmus)
    data["experiment"]["step"] = 0
    data["connections"] = ["src.u -> gain.y", "nope.y -> gain.u"]
    err = expect(
        tmp_path,
        capsys,
        data,
        "experiment.step",
        "src.u is an input",
        "gain.y is an output",
        "unknown component 'nope'",
    )
    assert len(err.strip().splitlines()) >= 4


def test_bad_algorithm_and_record_pattern(test_fmus):
    data = base(test_fmus)
    data["experiment"]["algorithm"] = "jacobbi"
    data["record"] = {"variables": ["gian.*"], "interval": 0.0025}
    with pytest.raises(ValidationError) as info:
        load(data)
    text = str(info.value)
    assert "did you mean jacobi?" in text
    assert "record.variables.0: pattern 'gian.*' matches no variable (did you mean gain?)" in text
    assert "record.interval: expected a whole multiple of the step" in text


def test_event_on_a_fixed_parameter(test_fmus):
    data = base(test_fmus)
    data["events"] = [{"at": 0.005, "set": {"src.y0": 1.0}}]
    with pytest.raises(ValidationError, match="expected an input or a tunable parameter"):
        load(data)


def test_unconnected_inputs_are_a_warning(tmp_path, test_fmus):
    system = load(base(test_fmus))
    assert any("component src: unconnected inputs u, n_in, flag_in" in w for w in system.warnings)


def test_inputs_declared_open_are_no_warning_and_must_be_inputs(test_fmus):
    data = base(test_fmus)
    data["components"]["src"]["open"] = ["u", "flag_in"]
    warned = [w for w in load(data).warnings if "component src" in w]
    assert warned == ["component src: unconnected inputs n_in (list those left open on purpose "
                      "under components.src.open)"]  # fmt: skip
    data["components"]["src"]["open"] = ["u", "n_in", "flag_in"]
    assert not [w for w in load(data).warnings if "component src" in w]
    data["components"]["src"]["open"] = ["u", "y", "n_inn"]
    with pytest.raises(ValidationError) as refused:
        load(data)
    assert refused.value.problems == [
        "<dict>: components.src.open.1: expected an input (left open on purpose), src.y is an "
        "output",
        "<dict>: components.src.open.2: component src has no variable 'n_inn' (did you mean "
        "n_in?)",
    ]  # fmt: skip


def test_extends_include_and_overrides(tmp_path, test_fmus):
    (tmp_path / "fmus").mkdir()
    (tmp_path / "fmus" / "gain.fmu").write_bytes(test_fmus["QttGain"].read_bytes())
    parent = base(test_fmus)
    parent["components"]["gain"]["fmu"] = "fmus/gain.fmu"  # relative to the parent file
    (tmp_path / "base.yaml").write_text(yaml.safe_dump(parent, sort_keys=False))
    (tmp_path / "rec.yaml").write_text(yaml.safe_dump({"record": {"variables": ["gain.y"]}}))
    child = tmp_path / "sub" / "child.yaml"
    child.parent.mkdir()
    child.write_text(
        yaml.safe_dump(
            {
                "extends": "../base.yaml",
                "include": ["../rec.yaml"],
                "experiment": {"stop": 0.02},
                "components": {"gain": {"parameters": {"b": 0.5}}},
            }
        )
    )
    system = load(child, ["gain.k=4", "experiment.seed=7"], stop=0.03)
    gain = system.component("gain")
    assert gain.fmu == (tmp_path / "fmus" / "gain.fmu").resolve()
    assert dict(gain.values) == {"k": 4.0, "b": 0.5}
    assert system.experiment.stop == 0.03 and system.experiment.seed == 7
    assert [v.full for v in system.record] == ["gain.y"]
    # the seed reaches the component with an Integer parameter "seed": seed + index
    assert dict(system.component("src").values)["seed"] == 7


def test_problem_names_the_file_that_set_the_key(tmp_path, test_fmus):
    parent = base(test_fmus)
    parent["experiment"]["step"] = -1.0
    (tmp_path / "base.yaml").write_text(yaml.safe_dump(parent, sort_keys=False))
    child = tmp_path / "child.yaml"
    child.write_text("extends: base.yaml\n")
    with pytest.raises(ValidationError) as info:
        load(child)
    assert str(info.value).startswith(f"{tmp_path / 'base.yaml'}: experiment.step:")


def test_set_unknown_component_did_you_mean(test_fmus):
    with pytest.raises(ConfigError, match=r"unknown component 'gian' \(did you mean gain\?\)"):
        load(base(test_fmus), ["gian.k=1"])


def test_extends_edits_the_base_connections(tmp_path, test_fmus):
    """connections: {add, remove} relative to the base; a removal that matches nothing fails."""
    parent = tmp_path / "parent.yaml"
    parent.write_text(yaml.safe_dump(base(test_fmus)))
    child = tmp_path / "child.yaml"
    child.write_text(
        "extends: parent.yaml\n"
        "connections:\n  remove: [gain.u]\n  add: [{from: src.y, to: gain.u, factor: 3.0}]\n"
    )
    system = load(child)
    assert [(c.source.full, c.target.full, c.factor) for c in system.connections] == [
        ("src.y", "gain.u", 3.0)
    ]
    child.write_text("extends: parent.yaml\nconnections: {remove: ['gain.nothing']}\n")
    with pytest.raises(ConfigError, match="matches no connection"):
        load(child)
    child.write_text("extends: parent.yaml\nconnections: {replace: []}\n")
    with pytest.raises(ConfigError, match="unknown key"):
        load(child)


def test_a_part_edits_the_connections_of_the_config_it_is_put_on(tmp_path, test_fmus):
    """``extends: [full.yaml, part.yaml]``: the part's {add, remove} edits the full config's
    list (it is loaded alone first, with no list to edit); a part used alone adds to nothing."""
    full = base(test_fmus)
    (tmp_path / "full.yaml").write_text(yaml.safe_dump(full))
    part = {
        "components": {"other": {"fmu": full["components"]["gain"]["fmu"]}},
        "connections": {"remove": ["gain.u"], "add": ["src.y -> other.u", "other.y -> gain.u"]},
    }
    (tmp_path / "part.yaml").write_text(yaml.safe_dump(part))
    child = tmp_path / "child.yaml"
    child.write_text("extends: [full.yaml, part.yaml]\n")
    system = load(child)
    assert [(c.source.full, c.target.full) for c in system.connections] == [
        ("src.y", "other.u"),
        ("other.y", "gain.u"),
    ]
    child.write_text("extends: part.yaml\n")  # nothing to remove from: the typo rule holds
    with pytest.raises(ConfigError, match="matches no connection"):
        load(child)


def test_the_wind_part_records_what_the_paper_scenario_records():
    """configs/parts/wind.yaml replaces the record list: it must keep paper_scenario.yaml's."""
    scenario = yaml.safe_load(open("configs/paper_scenario.yaml"))["record"]
    wind = yaml.safe_load(open("configs/parts/wind.yaml"))["record"]
    assert wind["interval"] == scenario["interval"]
    assert wind["variables"][: len(scenario["variables"])] == scenario["variables"]
    system = load("configs/paper_wind_pid.yaml")
    assert {"wind.wx -> uav.wind_x", "wind.wz -> uav.wind_z"} <= {
        f"{c.source.full} -> {c.target.full}" for c in system.connections
    }
