"""Anyone's FMUs in the master: Enumeration and String variables (a C FMU), capability flags."""

from __future__ import annotations

from pathlib import Path

import pytest

from orchestrator import load, run
from quadtrack.cli import main

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def cenum(test_fmus):
    if "CEnum" not in test_fmus:
        pytest.skip("no C compiler")
    return str(test_fmus["CEnum"])


def system(cenum, **extra) -> dict:
    return {
        "experiment": {"stop": 0.005, "step": 0.001},
        "components": {
            "a": {"fmu": cenum, "parameters": {"mode": 2, "label": "left"}, "start": {"u": 1.5}},
            "b": {"fmu": cenum, "parameters": {"label": "right"}},
        },
        "connections": ["a.y -> b.u", "a.mode_out -> b.mode_in", "a.label_out -> b.text_in"],
        **extra,
    }


def test_enumerations_and_strings_connect_set_and_record(cenum):
    result = run(system(cenum))
    # a: mode 2 (negate) from its parameter; b takes a's mode through the connection
    assert list(result["a.mode_out"]) == [2] * 6
    assert list(result["b.mode_out"]) == [2] * 6
    assert result["a.y"][-1] == -1.5 and result["b.y"][-1] == 1.5
    # the String crossed: b's label_out is "right/left/" (a's label_out is "left/")
    assert result["b.label_length"][-1] == len("right/left/")
    assert "a.label_out" not in result.dtype.names  # Strings are not recorded


def test_a_string_in_a_record_pattern_is_left_out_with_a_warning(cenum):
    checked = load(system(cenum, record={"variables": ["a.*"]}))
    assert any("a.label_out" in w and "not recorded" in w for w in checked.warnings)
    assert "a.label_out" not in [v.full for v in checked.record]
    assert "a.mode_out" in [v.full for v in checked.record]


def test_values_of_the_wrong_type_are_named(cenum):
    from orchestrator.errors import ValidationError

    bad = system(cenum)
    bad["components"]["a"]["parameters"] = {"mode": "negate?", "label": 3}
    with pytest.raises(ValidationError) as error:
        load(bad)
    assert "components.a.parameters.mode: expected one of the items double, negate" in str(
        error.value
    )
    assert "components.a.parameters.label: expected a String" in str(error.value)


def test_info_lists_enumerations_and_strings(cenum, capsys):
    assert main(["info", cenum]) == 0
    out = capsys.readouterr().out
    assert "mode_out" in out and "Enumeration" in out and "label_out" in out and "String" in out


def test_an_enumeration_may_be_set_by_item_name(cenum):
    data = system(cenum)
    data["components"]["a"]["parameters"]["mode"] = "negate"
    assert dict(load(data).component("a").values)["mode"] == 2


def _flagged(test_fmus, tmp_path, flag: str):
    """A copy of the CGain FMU whose modelDescription sets ``flag="true"``."""
    import zipfile

    if "CGain" not in test_fmus:
        pytest.skip("no C compiler")
    target = tmp_path / f"CGain_{flag}.fmu"
    with zipfile.ZipFile(test_fmus["CGain"]) as source, zipfile.ZipFile(target, "w") as out:
        for item in source.infolist():
            data = source.read(item)
            if item.filename == "modelDescription.xml":
                data = data.replace(
                    b'modelIdentifier="cgain"', f'modelIdentifier="cgain" {flag}="true"'.encode()
                )
            out.writestr(item, data)
    return str(target)


def test_an_fmu_that_may_be_instantiated_once_is_used_once(test_fmus, tmp_path):
    from orchestrator.errors import ValidationError

    fmu = _flagged(test_fmus, tmp_path, "canBeInstantiatedOnlyOncePerProcess")
    one = {"experiment": {"stop": 0.002}, "components": {"a": {"fmu": fmu}}}
    assert load(one).component("a")
    two = {"experiment": {"stop": 0.002}, "components": {"a": {"fmu": fmu}, "b": {"fmu": fmu}}}
    with pytest.raises(
        ValidationError,
        match=r"components\.b\.fmu: FMU cgain can be "
        r"instantiated only once per process .* component a uses it already",
    ):
        load(two)


def test_info_shows_the_capability_flags(test_fmus, tmp_path, capsys):
    fmu = _flagged(test_fmus, tmp_path, "canBeInstantiatedOnlyOncePerProcess")
    assert main(["info", fmu]) == 0
    assert (
        "canBeInstantiatedOnlyOncePerProcess: one instance per process" in capsys.readouterr().out
    )


def test_a_foreign_target_is_refused_at_load_by_the_mission(test_fmus, tmp_path, capsys):
    """Replacing the GroundTarget by an FMU without its variables: exit 2 before the run,
    naming the role (not a crash in the metrics after it)."""
    config = tmp_path / "swap.yaml"
    config.write_text(
        f"extends: {ROOT / 'configs' / 'paper.yaml'}\n"
        f"components:\n  target: {{fmu: {test_fmus['QttGain']}}}\n"
        "connections:\n  remove: ['target.* -> camera.*']\n"
    )
    assert main(["run", str(config), "--quiet", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "mission.roles.target: component target cannot be the mission's target" in err
    assert not (tmp_path / "out").exists()


def test_an_output_that_is_not_finite_after_initialization_is_named_so(test_fmus):
    """CGain's y = k u overflows to inf as soon as it is initialized: the error says so, at
    the start time (not at the end of the first step)."""
    from orchestrator.errors import OutputError

    if "CGain" not in test_fmus:
        pytest.skip("no C compiler")
    config = {
        "experiment": {"stop": 0.01},
        "components": {
            "c": {"fmu": str(test_fmus["CGain"]), "parameters": {"k": 1.0e308},
                  "start": {"u": 1.0e308}},
        },
    }  # fmt: skip
    with pytest.raises(OutputError, match=r"output y is inf after initialization \(at t = 0 s\)"):
        run(config)
