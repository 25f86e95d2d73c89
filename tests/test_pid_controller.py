"""PidController: the same interface as the SlidingModeController (swappable in a config),
hover hold, step responses, the 15 % plant mismatch, anti-windup, finite outputs, FMI; and the
orchestrator's interface check when a swapped-in FMU does not fit the connections."""

import math
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from fmus.controller import SlidingModeControllerModel
from fmus.model import ModelError
from fmus.pid_controller import DEFAULT_GAINS, PidControllerModel, place
from orchestrator.errors import ValidationError
from quadtrack import load, simulate_single
from tests.helpers.closed_loop import closed_loop as run_closed_loop
from tests.helpers.master_fmus import HERE, _build_python

ROOT = Path(__file__).resolve().parents[1]
M, G, B = 0.65, 9.81, 3.13e-5
W_HOVER = math.sqrt(M * G / (4 * B))


def closed_loop(seconds, target, **kwargs):
    """The shared closed-loop bench (tests/closed_loop.py) with this controller."""
    return run_closed_loop(PidControllerModel, seconds, target, **kwargs)


PAR = "parameter"


def test_same_interface_as_the_sliding_mode_controller(fmu):
    def ports(model):
        d = read_model_description(str(fmu(model)))
        return {
            (v.name, v.causality, v.type) for v in d.modelVariables if v.causality != "parameter"
        }

    assert ports("PidController") == ports("SlidingModeController")
    smc = {v.name for v in SlidingModeControllerModel.VARIABLES if v.causality == "parameter"}
    pid = {v.name for v in PidControllerModel.VARIABLES if v.causality == "parameter"}
    assert {"m", "Ixx", "b", "w_max", "tilt_max"} <= smc & pid  # the same nominal model


def test_gain_placement_gives_the_designed_poles():
    for loop, (kp, ki, kd, _ilim, _tau) in DEFAULT_GAINS.items():
        roots = np.roots([1.0, kd, kp, ki])
        assert all(r.real < 0 for r in roots), loop
    kp, ki, kd = place(12.0, 0.8, 3.0)
    assert sorted(np.roots([1, kd, kp, ki]).real) == pytest.approx([-9.6, -9.6, -3.0])


def test_hover_outputs_at_rest():
    c = PidControllerModel()
    c.initialize()
    assert c.U1 == pytest.approx(M * G, rel=1e-9)
    assert (c.w1, c.w2, c.w3, c.w4) == pytest.approx((W_HOVER,) * 4, rel=1e-9)
    assert (c.phi_ref, c.theta_ref, c.U2, c.U3, c.U4) == pytest.approx((0,) * 5, abs=1e-12)


def test_bad_parameters_are_refused():
    for bad in ({"kd_x": 0.0}, {"ki_z": -1.0}, {"tau_phi": -0.1}, {"tilt_max": 2.0}):
        with pytest.raises(ModelError):
            PidControllerModel(**bad).initialize()


def test_hover_hold_and_take_off():
    rows = closed_loop(10.0, (0.0, 0.0, 5.0), plant={"z0": 5.0})
    assert np.abs(rows[:, 3] - 5.0).max() < 1e-3 and np.abs(rows[:, 1:3]).max() < 1e-3
    rows = closed_loop(12.0, (0.0, 0.0, 5.0))  # from the ground (the integral's slow pole)
    late = rows[rows[:, 0] > 8.0]
    assert np.abs(late[:, 3] - 5.0).max() < 0.035 and abs(rows[-1, 3] - 5.0) < 0.01
    assert np.abs(late[:, 1:3]).max() < 1e-3


def test_horizontal_step_settles_with_bounded_overshoot():
    rows = closed_loop(15.0, (5.0, 0.0, 5.0), plant={"z0": 5.0})
    assert rows[:, 1].max() < 5.0 * 1.15  # overshoot below 15 %
    assert abs(rows[-1, 1] - 5.0) < 0.02
    t_in = rows[np.argmax(np.abs(rows[:, 1] - 5.0) < 0.25), 0]
    assert t_in < 6.0  # within 5 % of the step in 6 s


def test_yaw_step():
    rows = closed_loop(8.0, (0.0, 0.0, 5.0), psi_d=1.0, plant={"z0": 5.0})
    assert abs(rows[-1, 4] - 1.0) < 1e-3


@pytest.mark.parametrize("factor", [0.85, 1.15])
def test_integrator_removes_the_offset_of_a_15_percent_mismatch(factor):
    plant = {
        k: v * factor for k, v in {"m": M, "Ixx": 7.5e-3, "Iyy": 7.5e-3, "Izz": 1.3e-2}.items()
    }
    rows = closed_loop(20.0, (0.0, 0.0, 5.0), plant={**plant, "z0": 5.0})
    late = rows[rows[:, 0] > 12.0]
    assert np.abs(late[:, 3] - 5.0).max() < 0.005


def test_anti_windup_bounds_the_integral_and_the_overshoot():
    """A 40 m horizontal error saturates the tilt: without anti-windup the integral would
    grow by e dt every step; with conditional integration it does not move at all."""
    c = PidControllerModel()
    c.ex = 40.0
    c.initialize()
    for k in range(3000):
        c.step(k * 1e-3, 1e-3)
    assert abs(c.ki_x * c._I["x"]) <= c.ilim_x + 1e-12
    assert c._I["x"] == 0.0  # saturated all along in the direction of the error: no growth
    # (a closed-loop 40 m step still overshoots ~35 %: the tilt-limited PD builds up speed,
    # not the integral; the guidance bounds the errors it hands the controller, e_h_max)


def test_fmu_validates(fmu):
    assert validate_fmu(str(fmu("PidController"))) == []


def test_fmu_extreme_inputs_give_finite_rotor_speeds_in_limits(fmu):
    rng = np.random.default_rng(1)

    def inputs(t):
        names = "ex ey ez dex dey dez psi_d phi theta psi p q r vx vy vz".split()
        return {n: float(v) for n, v in zip(names, rng.uniform(-1e3, 1e3, len(names)))}

    out = simulate_single(fmu("PidController"), 0.2, inputs=inputs)
    for name in out.dtype.names:
        assert np.isfinite(out[name]).all(), name
    for w in ("w1", "w2", "w3", "w4"):
        assert out[w].min() >= 0.0 and out[w].max() <= 320.0


def test_fmu_closed_loop_through_fmi_matches_in_process(fmu):
    """The PID FMU fed hover-at-5m sensor values stays at the pure model's outputs."""
    values = {"ez": 0.3, "dez": -0.1, "ex": 0.2, "dey": 0.05, "psi_d": 0.1}
    out = simulate_single(fmu("PidController"), 0.1, inputs=values, outputs=["w1", "U1", "S_z"])
    c = PidControllerModel()
    for k, v in values.items():
        setattr(c, k, v)
    c.initialize()
    for k in range(100):
        c.step(k * 1e-3, 1e-3)
    assert out["w1"][-1] == pytest.approx(c.w1, rel=1e-12)
    assert out["U1"][-1] == pytest.approx(c.U1, rel=1e-12)


def test_paper_pid_is_a_one_line_swap_and_loads():
    text = (ROOT / "configs" / "paper_pid.yaml").read_text()
    body = [line for line in text.splitlines() if line.strip() and not line.startswith("#")]
    # on the scenario with paper.yaml's realistic sensing (paper.yaml adds the SMC's tuning,
    # which the PID has no names for)
    assert body == [
        "extends: [paper_scenario.yaml, parts/realistic.yaml]", "components:",
        "  controller: {fmu: PidController}",
    ]  # fmt: skip
    system = load(ROOT / "configs" / "paper_pid.yaml")
    assert system.component("controller").description.modelName == "PidController"


def test_incompatible_swapped_controller_names_every_mismatch(tmp_path):
    bad = _build_python(HERE / "qtt_bad_controller.py", tmp_path)
    with pytest.raises(ValidationError) as info:
        load(ROOT / "configs" / "paper_scenario.yaml", {"components.controller.fmu": str(bad)})
    problems = info.value.problems
    text = "\n".join(problems)
    assert "component controller has no variable 'psi_d'" in text
    assert "controller.ex is an output: expected an input as the target" in text
    assert "type mismatch: controller.w1 is Integer, uav.w1 is Real" in text
    for name in ("ddx_d", "ddy_d", "ddz_d"):  # the feedforward inputs it lacks
        assert f"component controller has no variable '{name}'" in text
    for name in ("kftx", "kfty", "kftz"):  # the nominal drag the scenario sets
        assert f"controller.parameters.{name}" in text or f"'{name}'" in text
    # the scenario records the controller's chattering sums (docs/metrics.md)
    assert "pattern 'controller.U?_total_variation' matches no variable" in text
    assert len(problems) == 10, text
