"""The GroundTarget FMU: each motion against its exact solution or its bounds, through FMI and
as a pure class (long runs), and the seeded random manoeuvres."""

import math

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from fmus.model import ModelError
from fmus.target import GroundTargetModel, advance
from orchestrator.errors import SlaveError
from quadtrack import simulate_single

OUTPUTS = ["xt", "yt", "zt", "psit", "vxt", "vyt", "axt", "ayt", "vt", "wt"]
BOUNDS = {"v_max": 2.0, "turn_rate_max": 0.5, "a_max": 1.0}


def run_fmu(fmu, stop_time, **start_values):
    return simulate_single(
        fmu("GroundTarget"), stop_time=stop_time, step=1e-3, start_values=start_values,
        outputs=OUTPUTS,
    )  # fmt: skip


def run_model(stop_time, dt=1e-2, **params):
    """A long run of the pure class: the outputs after every step, as arrays."""
    target = GroundTargetModel(**params)
    target.initialize()
    n = int(round(stop_time / dt))
    rows = np.empty((n + 1, len(OUTPUTS)))
    rows[0] = [getattr(target, o) for o in OUTPUTS]
    for k in range(n):
        target.step(k * dt, dt)
        rows[k + 1] = [getattr(target, o) for o in OUTPUTS]
    return {o: rows[:, i] for i, o in enumerate(OUTPUTS)}


def assert_within_bounds(r, v_max, turn_rate_max, a_max, dt):
    speed = np.hypot(r["vxt"], r["vyt"])
    assert np.all(speed <= v_max + 1e-9) and np.all(r["vt"] >= 0.0)
    assert np.all(np.abs(r["wt"]) <= turn_rate_max + 1e-12)
    # Turn rate and accelerations from finite differences of the outputs (independent).
    assert np.all(np.abs(np.diff(r["psit"])) <= turn_rate_max * dt + 1e-12)
    assert np.all(np.abs(np.diff(r["vt"])) <= a_max * dt + 1e-12)
    # Tangential and lateral parts of the reported acceleration, each within a_max.
    c, s = np.cos(r["psit"]), np.sin(r["psit"])
    tangential = r["axt"] * c + r["ayt"] * s
    lateral = -r["axt"] * s + r["ayt"] * c
    assert np.all(np.abs(tangential) <= a_max + 1e-9)
    assert np.all(np.abs(lateral) <= a_max + 1e-9)
    # Velocity is the derivative of position (exact steps: mean of the end velocities ~ chord).
    chord_x, chord_y = np.diff(r["xt"]) / dt, np.diff(r["yt"]) / dt
    mean_vx = 0.5 * (r["vxt"][1:] + r["vxt"][:-1])
    mean_vy = 0.5 * (r["vyt"][1:] + r["vyt"][:-1])
    assert np.max(np.abs(chord_x - mean_vx)) < a_max * dt
    assert np.max(np.abs(chord_y - mean_vy)) < a_max * dt
    assert np.all(r["zt"] == 0.0)


def test_fmu_validates(fmu):
    assert validate_fmu(str(fmu("GroundTarget"))) == []


def test_static_target_stays_put(fmu):
    r = run_fmu(fmu, 1.0, motion=0, xt0=3.0, yt0=-2.0, psit0=0.4)
    assert np.all(r["xt"] == 3.0) and np.all(r["yt"] == -2.0) and np.all(r["psit"] == 0.4)
    for name in ("vxt", "vyt", "axt", "ayt", "zt"):
        assert np.all(r[name] == 0.0)


def test_straight_line_is_exact(fmu):
    psi, v = 0.6, 1.4
    r = run_fmu(fmu, 2.0, motion=1, xt0=1.0, yt0=2.0, psit0=psi, speed=v)
    t = r["time"]
    np.testing.assert_allclose(r["xt"], 1.0 + v * t * math.cos(psi), atol=1e-12)
    np.testing.assert_allclose(r["yt"], 2.0 + v * t * math.sin(psi), atol=1e-12)
    np.testing.assert_allclose(r["vxt"], v * math.cos(psi), atol=1e-12)
    assert np.all(r["axt"] == 0.0) and np.all(r["ayt"] == 0.0)


def test_speed_above_v_max_is_clipped(fmu):
    r = run_fmu(fmu, 0.1, motion=1, speed=5.0, v_max=2.0)
    np.testing.assert_allclose(np.hypot(r["vxt"], r["vyt"]), 2.0)


def test_circle_is_exact_with_centripetal_acceleration(fmu):
    v, w, psi0, x0, y0 = 1.0, 1.0 / 6.0, 0.3, 8.0, 7.0
    r = run_fmu(fmu, 2.0, motion=2, speed=v, turn_rate=w, psit0=psi0, xt0=x0, yt0=y0)
    radius = v / w
    cx, cy = x0 - radius * math.sin(psi0), y0 + radius * math.cos(psi0)  # centre on the left
    np.testing.assert_allclose(np.hypot(r["xt"] - cx, r["yt"] - cy), radius, atol=1e-12)
    t = r["time"]
    np.testing.assert_allclose(r["psit"], psi0 + w * t, atol=1e-12)
    np.testing.assert_allclose(r["xt"], cx + radius * np.sin(psi0 + w * t), atol=1e-12)
    np.testing.assert_allclose(np.hypot(r["axt"], r["ayt"]), v * w, atol=1e-12)
    # The acceleration points to the centre.
    to_centre = np.array([cx - r["xt"], cy - r["yt"]])
    dots = (r["axt"] * to_centre[0] + r["ayt"] * to_centre[1]) / radius
    np.testing.assert_allclose(dots, v * w, atol=1e-12)


def test_circle_turn_rate_is_limited_by_turn_rate_max_and_lateral_acceleration():
    r = run_model(20.0, motion=2, speed=1.0, turn_rate=2.0, turn_rate_max=0.5, a_max=1.0)
    np.testing.assert_allclose(r["wt"], 0.5)
    r = run_model(20.0, motion=2, speed=2.0, turn_rate=-0.9, turn_rate_max=1.0, a_max=1.0)
    np.testing.assert_allclose(r["wt"], -0.5)  # |v w| <= a_max
    assert_within_bounds(r, 2.0, 1.0, 1.0, 1e-2)


def test_stop_and_go_profile(fmu):
    r = run_fmu(fmu, 9.0, motion=3, speed=1.5, t_go=4.0, t_stop=3.0, a_max=1.0, turn_rate=0.0)
    t, v = r["time"], r["vt"]
    # Accelerates at a_max from rest, cruises, then decelerates at a_max when stopped.
    np.testing.assert_allclose(v[t <= 1.5], t[t <= 1.5], atol=1e-9)
    assert np.all(v[(t > 1.51) & (t <= 4.0)] == pytest.approx(1.5))
    stop = (t > 4.001) & (t < 5.49)
    np.testing.assert_allclose(v[stop], 1.5 - (t[stop] - 4.0), atol=1e-9)
    assert np.all(v[(t > 5.51) & (t <= 7.0)] == 0.0)
    assert v[-1] > 0.0  # the next go command
    # Distance of one go phase: 1.5 * 4 (command time, trapezoid) exactly.
    x_stopped = r["xt"][(t > 5.6) & (t < 7.0)]
    assert np.ptp(x_stopped) == 0.0
    assert x_stopped[0] - 8.0 == pytest.approx(1.5 * 4.0, abs=1e-9)


def test_stop_and_go_bounds_over_a_long_run():
    r = run_model(300.0, motion=3, speed=1.8, turn_rate=0.4, **BOUNDS)
    assert_within_bounds(r, dt=1e-2, **BOUNDS)
    assert np.min(r["vt"]) == 0.0 and np.max(r["vt"]) == pytest.approx(1.8)


@pytest.mark.parametrize("seed", [0, 1, 7])
def test_random_manoeuvres_stay_within_bounds_over_a_long_run(seed):
    r = run_model(600.0, motion=4, seed=seed, **BOUNDS)
    assert_within_bounds(r, dt=1e-2, **BOUNDS)
    # It does manoeuvre: both turn directions and a spread of speeds.
    assert r["wt"].min() < -0.1 and r["wt"].max() > 0.1
    assert np.ptp(r["vt"]) > 0.5 * BOUNDS["v_max"]


def test_random_motion_is_reproduced_by_its_seed(fmu):
    a = run_fmu(fmu, 6.0, motion=4, seed=3, manoeuvre_period=1.0)
    b = run_fmu(fmu, 6.0, motion=4, seed=3, manoeuvre_period=1.0)
    c = run_fmu(fmu, 6.0, motion=4, seed=4, manoeuvre_period=1.0)
    for name in OUTPUTS:
        np.testing.assert_array_equal(a[name], b[name])
    assert not np.array_equal(a["xt"], c["xt"])
    # The pure class gives the same motion as the FMU.
    r = run_model(6.0, dt=1e-3, motion=4, seed=3, manoeuvre_period=1.0)
    np.testing.assert_allclose(r["xt"], a["xt"], atol=1e-12)


def test_exact_step_matches_a_fine_numerical_integration():
    """advance() against many tiny Euler-midpoint steps, for several (a, w), incl. w ~ 0."""
    for a, w in ((0.7, 0.4), (-0.5, -0.3), (0.3, 1e-6), (0.0, 0.0), (1.0, 2.0)):
        x, y, psi, v = advance(1.0, 2.0, 0.5, 1.2, a, w, 0.5)
        n, h = 20000, 0.5 / 20000
        xs, ys = 1.0, 2.0
        for k in range(n):
            sm = (k + 0.5) * h
            vm, pm = 1.2 + a * sm, 0.5 + w * sm
            xs += h * vm * math.cos(pm)
            ys += h * vm * math.sin(pm)
        assert x == pytest.approx(xs, abs=1e-9) and y == pytest.approx(ys, abs=1e-9)
        assert psi == pytest.approx(0.5 + w * 0.5) and v == pytest.approx(1.2 + a * 0.5)


@pytest.mark.parametrize(
    "name, value", [("motion", 7), ("v_max", 0.0), ("a_max", -1.0), ("half_size", 0.0)]
)
def test_bad_parameter_fails_initialization_naming_it(fmu, name, value):
    with pytest.raises(ModelError, match=f"parameter {name}"):
        GroundTargetModel(**{name: value}).initialize()
    with pytest.raises(SlaveError) as error:
        simulate_single(fmu("GroundTarget"), stop_time=0.01, start_values={name: value})
    assert f"parameter {name}" in str(error.value)
