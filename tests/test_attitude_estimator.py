"""The AttitudeEstimator FMU: through FMI (fmpy and the project's master) against its pure
model and a known rotation, its one-line failures, and in the mission's loop
(configs/parts/ahrs.yaml) with the FMUs and in process to the same bits."""

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from fmus.attitude_estimator import AttitudeEstimatorModel
from orchestrator.errors import SlaveError
from quadtrack import load, simulate, simulate_single

ROOT = Path(__file__).resolve().parents[1]
G = 9.81
R_YAW, BIAS = 0.2, (0.003, -0.002, 0.004)  # a constant yaw rate, a gyro bias (rad/s)
FIELD = (2.5e-5, 0.0, -4.3e-5)  # declination 0, inclination 60 deg


def _inputs(t: float) -> dict:
    """A level vehicle turning at R_YAW: the yaw is R_YAW t, the sensors ideal but the gyro
    (biased); the GPS told invalid (gravity-referenced tilt)."""
    c, s = math.cos(R_YAW * t), math.sin(R_YAW * t)
    return {
        "gyro_x": BIAS[0], "gyro_y": BIAS[1], "gyro_z": R_YAW + BIAS[2],
        "acc_x": 0.0, "acc_y": 0.0, "acc_z": G,
        "mag_x": c * FIELD[0], "mag_y": -s * FIELD[0], "mag_z": FIELD[2],
        "gps_valid": False,
    }  # fmt: skip


OUTPUTS = ["phi", "theta", "psi", "p", "q", "r", "psi_dot", "bias_x", "bias_y", "bias_z",
           "gps_used", "aligned"]  # fmt: skip


def test_the_fmu_validates_with_units_and_descriptions(fmu):
    path = fmu("AttitudeEstimator")
    assert validate_fmu(str(path)) == []
    variables = read_model_description(str(path)).modelVariables
    assert all(v.description for v in variables)
    units = {v.name: v.unit for v in variables}
    assert units["gyro_x"] == "rad/s" and units["psi_dot"] == "rad/s" and units["k_acc"] == "1/s"


def test_through_fmi_it_follows_a_known_turn_and_learns_the_gyro_bias(fmu):
    """Through fmpy at 10 ms for 60 s: the yaw follows R_YAW t, the bias estimates converge to
    the injected bias, and the FMU's outputs are the pure model's to the bit."""
    h, seconds = 0.01, 60.0

    def sensors(t):  # the inputs of the step from t: the readings at its end, as in the loop
        return _inputs(t + h)

    r = simulate_single(fmu("AttitudeEstimator"), stop_time=seconds, step=h, inputs=sensors,
                        outputs=OUTPUTS)  # fmt: skip
    final = r[-1]
    assert final["aligned"] and not final["gps_used"]
    assert final["psi"] == pytest.approx(R_YAW * seconds, abs=2e-4)  # continuous: 12 rad
    assert (final["phi"], final["theta"]) == pytest.approx((0.0, 0.0), abs=1e-4)
    assert (final["bias_x"], final["bias_y"], final["bias_z"]) == pytest.approx(BIAS, abs=2e-5)
    assert final["psi_dot"] == pytest.approx(R_YAW, abs=2e-5)
    model = AttitudeEstimatorModel(**sensors(0.0))
    model.initialize()
    pure = [tuple(getattr(model, n) for n in OUTPUTS)]
    for k in range(len(r) - 1):
        for name, value in sensors(k * h).items():
            model.set(name, value)
        model.step(k * h, h)
        pure.append(tuple(getattr(model, n) for n in OUTPUTS))
    for i, name in enumerate(OUTPUTS):
        assert np.array_equal(r[name], np.array([row[i] for row in pure])), name


@pytest.mark.parametrize("name, value", [("k_acc", -1.0), ("gps_timeout", 0.0),
                                         ("bias_limit", math.inf)])  # fmt: skip
def test_a_bad_parameter_fails_initialization_naming_it(fmu, name, value):
    with pytest.raises(SlaveError, match=f"parameter {name} = "):
        simulate_single(fmu("AttitudeEstimator"), stop_time=0.01, start_values={name: value})


def test_garbage_gps_after_good_is_refused_through_fmi(fmu):
    """A static level vehicle with a good GPS (1 cm/s of noise), then garbage from 2 s
    (+/-100 m/s): used, then not, and the attitude does not move."""
    rng = np.random.default_rng(4)
    noise = rng.normal(0.0, 0.01, size=(4001, 3))
    garbage = rng.uniform(-100.0, 100.0, size=(4001, 3))

    def inputs(t):
        k = int(round(t / 1e-3))
        v = garbage[k] if t >= 2.0 else noise[k]
        return {"acc_z": G, "mag_x": FIELD[0], "mag_z": FIELD[2],
                "gps_vx": v[0], "gps_vy": v[1], "gps_vz": v[2]}  # fmt: skip

    r = simulate_single(fmu("AttitudeEstimator"), stop_time=4.0, inputs=inputs,
                        outputs=["phi", "theta", "gps_used"])  # fmt: skip
    t = r["time"]
    assert r["gps_used"][(t > 0.01) & (t < 2.0)].all()
    assert not r["gps_used"][t > 2.0005].any()  # (the inputs of a step: those at its start)
    assert np.max(np.abs(r["phi"][t > 1.0])) < 1e-3 and np.max(np.abs(r["theta"][t > 1.0])) < 1e-3


def test_through_fmi_a_gps_held_at_5_hz_does_not_tilt_the_estimate(fmu):
    """A level vehicle swinging along x (x = 0.06 sin(5 t): 1.5 m/s^2 at 0.8 Hz), pitched along
    its thrust, its exact velocity published at 5 Hz and held (a receiver's rate): through
    fmpy the pitch follows the truth within 1 mrad RMS in the alignment's fast loops (0.55 mrad;
    taking the held velocity for the present one tilted it by 20 mrad) and equals the pure
    model's to the bit."""
    h, amplitude, omega = 2e-3, 0.06, 5.0

    def inputs(t):  # the readings at the step's end
        t = t + h
        ax = -amplitude * omega**2 * math.sin(omega * t)
        theta = math.atan2(ax, G)
        c, s = math.cos(theta), math.sin(theta)
        sample = math.floor(t * 5.0 + 1e-9) / 5.0
        return {"gyro_y": G * -amplitude * omega**3 * math.cos(omega * t) / (G * G + ax * ax),
                "acc_z": math.hypot(ax, G),
                "mag_x": c * FIELD[0] - s * FIELD[2], "mag_z": s * FIELD[0] + c * FIELD[2],
                "gps_vx": amplitude * omega * math.cos(omega * sample)}  # fmt: skip

    r = simulate_single(fmu("AttitudeEstimator"), stop_time=6.0, step=h, inputs=inputs,
                        outputs=["theta", "gps_used"])  # fmt: skip
    t = r["time"]
    truth = np.arctan2(-amplitude * omega**2 * np.sin(omega * t), G)
    late = t > 2.0
    assert r["gps_used"][late].all()
    assert np.sqrt(np.mean((r["theta"] - truth)[late] ** 2)) < 1e-3
    model = AttitudeEstimatorModel(**inputs(-h))
    model.initialize()
    pure = [model.theta]
    for k in range(len(t) - 1):
        for name, value in inputs(k * h).items():
            model.set(name, value)
        model.step(k * h, h)
        pure.append(model.theta)
    assert np.array_equal(r["theta"], np.array(pure))


def _with_ahrs(tmp_path):
    config = tmp_path / "with_ahrs.yaml"
    config.write_text(f"extends: [{ROOT / 'configs/paper_ideal.yaml'}, "
                      f"{ROOT / 'configs/parts/ahrs.yaml'}]\n")  # fmt: skip
    return load(config, stop=2.0)


def test_in_the_mission_loop_the_fmus_and_the_pure_models_agree_to_the_bit(tmp_path):
    """configs/parts/ahrs.yaml on paper_ideal.yaml: the estimator feeds the controller, guidance and
    vision estimator (no uav.imu_* attitude reaches them), and 2 s of the mission through
    the FMUs equal the in-process run."""
    system = _with_ahrs(tmp_path)
    into = {(c.source.component, c.source.name, c.target.component, c.target.name)
            for c in system.connections}  # fmt: skip
    for consumer, name in [("controller", "phi"), ("controller", "p"), ("vision", "psi_dot"),
                           ("guidance", "theta")]:  # fmt: skip
        assert ("ahrs", name, consumer, name) in into
    assert not any(s == "uav" and n.startswith("imu_") and n[4:] in ("phi", "theta", "psi", "p",
                   "q", "r", "psi_dot") for s, n, _, _ in into)  # fmt: skip
    fmi, _ = simulate(system)
    plain, info = simulate(system, in_process=True)
    assert info["status"] == "completed"
    assert [n for n in fmi.dtype.names if not np.array_equal(fmi[n], plain[n])] == []
    assert np.max(np.abs(plain["ahrs.phi"] - plain["uav.phi"])) < math.radians(1.0)


def test_the_ahrs_part_records_what_the_paper_scenario_records():
    """configs/parts/ahrs.yaml replaces the record list: it must keep paper_scenario.yaml's."""
    scenario = yaml.safe_load(open(ROOT / "configs/paper_scenario.yaml"))["record"]
    part = yaml.safe_load(open(ROOT / "configs/parts/ahrs.yaml"))["record"]
    assert part["interval"] == scenario["interval"]
    assert part["variables"][: len(scenario["variables"])] == scenario["variables"]
    assert "ahrs.*" in part["variables"]
