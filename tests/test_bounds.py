"""The bounds of the models' parameters: declared once in the variable table (``Var.low``,
``Var.high``), written as ``min`` and ``max`` into both builds' model descriptions and into
the descriptions' text, checked at load by the master (every value a config, ``--set``, a
system parameter or an event sets) and at initialization by the FMU itself (for a host that
ignores them)."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import pytest
from fmpy import read_model_description, simulate_fmu

from fmus import MODELS, model_class
from fmus.fmi.build import fmu_path
from orchestrator.config.checks import variables_of
from orchestrator.errors import ValidationError
from orchestrator.fmi.types import value_of
from quadtrack import load

#: (model, parameter, min, max) adversarial inputs went through: each sizes work or memory,
#: or made the numerics overflow.
SIZING = [
    ("Camera", "decoys", 0, 64),
    ("Camera", "twins", 0, 64),
    ("Camera", "clutter", 0, 64),
    ("Camera", "width", 1, 4096),
    ("Camera", "height", 1, 4096),
    ("Camera", "blur", 0.0, 5.0),
    ("Camera", "decoy_ring_max", 0.0, 50.0),
    ("Camera", "twin_path_length", 0.0, 200.0),
    ("Camera", "image_noise", 0.0, 32.0),
    ("Camera", "frame_rate", None, 1000.0),
    ("Wind", "L_v", 1.0, 1e4),
    ("Wind", "L_w", 1.0, 1e4),
    ("Wind", "V_ref", 0.1, 100.0),
    ("Wind", "sigma_u", 0.0, 30.0),
]


@pytest.mark.parametrize("model", sorted(MODELS))
def test_every_default_lies_within_its_bounds(model):
    for var in model_class(model).VARIABLES:
        assert not var.out_of_bounds(var.start), (model, var.name, var.start, var.bounds_text)
        if var.low is not None and var.high is not None:
            assert var.low < var.high, var.name


def test_out_of_bounds_takes_nan_and_each_side():
    var = model_class("Wind").variable("L_v")
    assert [var.out_of_bounds(v) for v in (1.0, 1e4, 0.999, 1e4 + 1, math.nan)] == [
        False, False, True, True, True,
    ]  # fmt: skip
    assert not model_class("Wind").variable("seed").out_of_bounds(-(2**31))  # unbounded


@pytest.mark.parametrize("fmi", [2, 3])
def test_both_builds_declare_the_bounds_in_min_max_and_words(fmu, fmi):
    for model, name, low, high in SIZING:
        path = fmu(model) if fmi == 2 else fmu_path(model, fmi=3)
        variables = {v.name: v for v in read_model_description(str(path)).modelVariables}
        var = variables[name]
        written = (None if var.min is None else float(var.min),
                   None if var.max is None else float(var.max))  # fmt: skip
        assert written == (low, high), (fmi, model, name, written)
        words = model_class(model).variable(name).bounds_text
        assert var.description.endswith(f"({words}" + (f" {var.unit})" if var.unit and
                                        var.unit != "1" else ")")), var.description  # fmt: skip


@pytest.mark.parametrize(
    "config, model, name, value, words",
    [
        ("paper_rendered.yaml", "Camera", "decoys", 1000000, "[0, 64]"),
        ("paper_rendered.yaml", "Camera", "decoy_ring_max", 1e300, "[0, 50]"),
        ("paper_wind.yaml", "Wind", "L_v", 1e-300, "[1, 10000]"),
        ("paper_wind.yaml", "Wind", "L_w", 1e308, "[1, 10000]"),
        ("paper_wind.yaml", "Wind", "sigma_u", 1e300, "[0, 30]"),
        ("paper_wind.yaml", "Wind", "V_ref", 1e-300, "[0.1, 100]"),
    ],
)
def test_the_master_refuses_a_value_beyond_the_bounds_at_load(config, model, name, value,
                                                              words):  # fmt: skip
    path = Path(__file__).resolve().parents[1] / "configs" / config
    key = f"{model.lower()}.{name}"
    with pytest.raises(ValidationError) as refused:
        load(path, {key: value})
    message = str(refused.value)
    assert f"{name}: expected a value in {words} (min and max in the model description)" \
        in message, message  # fmt: skip
    high = model_class(model).variable(name).high
    load(path, {key: high})  # the bound itself is in


def test_a_host_that_ignores_the_bounds_gets_the_fmus_refusal(fmu, capfd):
    """fmpy sets a value beyond max without a word: the FMU's initialization refuses it,
    naming the parameter, and no step runs."""
    with pytest.raises(Exception):  # noqa: B017 - fmpy's FMICallException at the first step
        simulate_fmu(str(fmu("Wind")), stop_time=0.01, start_values={"L_v": 1e-300},
                     validate=False)  # fmt: skip
    assert "parameter L_v = 1e-300: expected 1 to 10000 m" in capfd.readouterr().err


def _description(**attributes):
    """A model description of one Real parameter ``p`` (fmpy's attribute names)."""
    declared = SimpleNamespace(min=attributes.pop("type_min", None),
                               max=attributes.pop("type_max", None), unit=None)  # fmt: skip
    var = SimpleNamespace(name="p", type="Real", causality="parameter", variability="fixed",
                          valueReference=0, declaredType=declared, unit=None,
                          min=attributes.get("min"), max=attributes.get("max"))  # fmt: skip
    return SimpleNamespace(modelVariables=[var])


def test_a_declared_types_bounds_apply_unless_the_variable_has_its_own():
    of_type = variables_of("c", _description(type_min="0", type_max="10"))["p"]
    assert (of_type.low, of_type.high) == (0.0, 10.0)
    own = variables_of("c", _description(type_min="0", type_max="10", max="2"))["p"]
    assert (own.low, own.high) == (0.0, 2.0)
    assert value_of(2.0, own) == 2.0
    with pytest.raises(ValueError, match=r"expected a value in \[0, 2\]"):
        value_of(2.5, own)
    unbounded = variables_of("c", _description(min="junk"))["p"]
    assert (unbounded.low, unbounded.high) == (None, None)
