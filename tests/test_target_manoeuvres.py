"""The GroundTarget's manoeuvring motions (fmus/target.py): the Singer turns' acceleration
against the closed form of a first-order Gauss-Markov process, the evasive jinks, the bounds
over long runs, the circle before ``t_manoeuvre``, and the seed, through FMI and pure."""

import math

import numpy as np
import pytest

from fmus.model import ModelError
from fmus.target import CIRCLE, EVASIVE, RANDOM, SINGER, STOP_AND_GO, GroundTargetModel
from orchestrator.errors import SlaveError
from quadtrack import simulate_single
from tests.test_target import BOUNDS, OUTPUTS, assert_within_bounds, run_fmu, run_model


def lateral(r):
    """The lateral (centripetal) part of the reported acceleration."""
    return -r["axt"] * np.sin(r["psit"]) + r["ayt"] * np.cos(r["psit"])


def autocorrelation(x, lags):
    x = x - x.mean()
    return np.array([np.mean(x[: x.size - k] * x[k:]) / np.mean(x * x) for k in lags])


@pytest.mark.parametrize("dt", [0.02, 0.25])
def test_singer_acceleration_has_the_stated_variance_and_correlation_time(dt):
    """Bounds far away (they never clip): the lateral acceleration of a 4000 s run has the
    variance sigma^2 and the autocorrelation exp(-d / tau) of the closed form, whatever the
    step (the samples are exact); the correlation time fitted to the measured autocorrelation
    is tau. Tolerances: about 4 standard errors (relative error of a variance estimate over T
    seconds about sqrt(2 tau / T) = 3 %)."""
    sigma, tau, v, w = 0.3, 2.0, 1.0, 0.1
    loose = {"turn_rate_max": 10.0, "a_max": 10.0, "v_max": 2.0}
    r = run_model(4000.0, dt=dt, motion=SINGER, speed=v, turn_rate=w, seed=3,
                  singer_acc_rms=sigma, singer_tau=tau, **loose)  # fmt: skip
    a = lateral(r)[1:]  # from the first step on (the initial output is the circle's)
    assert np.all(r["vt"] == v) and np.all(r["axt"] * np.cos(r["psit"]) + r["ayt"] *
                                           np.sin(r["psit"]) == pytest.approx(0.0, abs=1e-12))
    assert a.mean() == pytest.approx(v * w, abs=4 * sigma * math.sqrt(2 * tau / 4000.0))
    assert a.var() == pytest.approx(sigma**2, rel=0.12)
    delays = np.array([0.25, 0.5, 1.0, 2.0, 3.0])
    lags = np.round(delays / dt).astype(int)
    measured = autocorrelation(a, lags)
    np.testing.assert_allclose(measured, np.exp(-lags * dt / tau), atol=0.06)
    # the correlation time: least squares of log rho(d) = -d / tau through the origin
    d = lags * dt
    tau_fit = -np.sum(d * d) / np.sum(d * np.log(measured))
    assert tau_fit == pytest.approx(tau, rel=0.15)


def test_singer_is_clipped_to_the_lateral_bound_and_the_turn_rate():
    """A process larger than the bound: the lateral acceleration never exceeds
    min(a_max, v turn_rate_max), and the bound is reached (it clips)."""
    r = run_model(300.0, motion=SINGER, speed=1.5, turn_rate=0.0, singer_acc_rms=1.0, **BOUNDS)
    assert_within_bounds(r, dt=1e-2, **BOUNDS)
    bound = min(BOUNDS["a_max"], 1.5 * BOUNDS["turn_rate_max"])
    assert np.max(np.abs(lateral(r))) == pytest.approx(bound)


@pytest.mark.parametrize("motion", [SINGER, EVASIVE])
@pytest.mark.parametrize("seed", [0, 5])
def test_singer_and_evasive_stay_within_bounds_over_a_long_run(motion, seed):
    r = run_model(600.0, motion=motion, seed=seed, speed=1.2, turn_rate=0.2, **BOUNDS)
    assert_within_bounds(r, dt=1e-2, **BOUNDS)
    assert r["wt"].min() < -0.1 and r["wt"].max() > 0.1  # it turns both ways


def test_evasive_jinks_turn_hard_the_other_way_each_time():
    """Every jink turns at the bound, min(turn_rate_max, a_max / v) over the step, the
    opposite way to the one before; the jinks last jink_period on average; the speed commands
    spread over [0, v_max]. (turn_rate_max 1 rad/s: above 1 m/s the lateral bound binds.)"""
    period, seconds = 1.5, 900.0
    bounds = {**BOUNDS, "turn_rate_max": 1.0}
    r = run_model(seconds, motion=EVASIVE, seed=2, jink_period=period, **bounds)
    assert_within_bounds(r, dt=1e-2, **bounds)
    v_hi = np.maximum(r["vt"][1:], r["vt"][:-1])  # the faster end of each step
    moving = v_hi > 0.0
    w, v_hi = r["wt"][1:][moving], v_hi[moving]
    np.testing.assert_allclose(np.abs(w), np.minimum(1.0, bounds["a_max"] / v_hi), rtol=1e-12)
    assert np.any(v_hi < 0.9) and np.any(v_hi > 1.5)  # both bounds bind in turn
    ways = np.sign(w)
    turns = ways[np.flatnonzero(np.diff(ways)) + 1]  # the way of each jink after the first
    assert np.all(np.diff(turns) != 0)  # it alternates
    # jink durations uniform in [0.5, 1.5] x period: seconds / period of them within 5 % (the
    # relative std of their mean duration is 1 / sqrt(12 n), about 1 %)
    jinks = np.count_nonzero(np.diff(ways)) + 1
    assert jinks == pytest.approx(seconds / period, rel=0.05)
    assert np.ptp(r["vt"]) > 0.8 * bounds["v_max"]


@pytest.mark.parametrize("motion", [STOP_AND_GO, RANDOM, SINGER, EVASIVE])
def test_before_t_manoeuvre_the_target_is_on_the_circle_of_motion_2(motion):
    common = {"speed": 1.2, "turn_rate": 0.2, "seed": 4, "xt0": 3.0, "psit0": 0.7, "t_go": 1.0}
    circle = run_model(8.0, dt=1e-3, motion=CIRCLE, **common)
    moved = run_model(8.0, dt=1e-3, motion=motion, t_manoeuvre=5.0, **common)
    before = slice(0, 5001)  # the outputs up to t = 5 s: the step from 5 s on manoeuvres
    for name in OUTPUTS:
        assert np.array_equal(moved[name][before], circle[name][before]), name
    changed = [n for n in ("vt", "wt", "axt") if not np.array_equal(moved[n], circle[n])]
    assert changed  # and then it manoeuvres


def test_stop_and_go_cycles_start_at_t_manoeuvre():
    """From t_manoeuvre the go/stop cycle of motion 3 is the one that starts at 0 without it,
    shifted: the speed after the first go command decelerates at t_manoeuvre + t_go."""
    r = run_model(20.0, dt=1e-3, motion=STOP_AND_GO, t_manoeuvre=5.0, speed=1.5, t_go=4.0,
                  t_stop=3.0, turn_rate=0.0)  # fmt: skip
    t = np.arange(r["vt"].size) * 1e-3
    assert np.all(r["vt"][t <= 9.0] == pytest.approx(1.5))
    stop = (t > 9.001) & (t < 10.49)
    np.testing.assert_allclose(r["vt"][stop], 1.5 - (t[stop] - 9.0), atol=1e-9)
    # at rest (to the rounding of 1500 decrements of a_max dt) until the next go at 12 s
    assert np.all(r["vt"][(t > 10.51) & (t <= 12.0)] < 1e-12) and r["vt"][-1] > 0.1


@pytest.mark.parametrize("motion", [SINGER, EVASIVE])
def test_the_new_motions_are_reproduced_by_their_seed(fmu, motion):
    """Through FMI: the same seed gives the same path to the bit, another seed another; the
    pure class gives the FMU's path."""
    params = {"motion": motion, "jink_period": 0.5, "singer_acc_rms": 0.5, "singer_tau": 0.5}
    a = run_fmu(fmu, 4.0, seed=3, **params)
    b = run_fmu(fmu, 4.0, seed=3, **params)
    c = run_fmu(fmu, 4.0, seed=4, **params)
    for name in OUTPUTS:
        np.testing.assert_array_equal(a[name], b[name])
    assert not np.array_equal(a["xt"], c["xt"])
    r = run_model(4.0, dt=1e-3, seed=3, **params)
    for name in OUTPUTS:
        np.testing.assert_array_equal(r[name], a[name])


@pytest.mark.parametrize(
    "name, value",
    [("motion", 7), ("motion", -1), ("singer_tau", 0.0), ("singer_acc_rms", -0.1),
     ("jink_period", 0.0), ("t_manoeuvre", -1.0), ("t_manoeuvre", math.inf)],
)  # fmt: skip
def test_bad_manoeuvre_parameter_fails_initialization_naming_it(fmu, name, value):
    with pytest.raises(ModelError, match=f"parameter {name}"):
        GroundTargetModel(**{name: value}).initialize()
    with pytest.raises(SlaveError) as error:
        simulate_single(fmu("GroundTarget"), stop_time=0.01, start_values={name: value})
    assert f"parameter {name}" in str(error.value)
