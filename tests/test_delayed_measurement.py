"""Delayed measurements in the tracking filters (estimators/tracking/delayed.py): the exact
closed form against the reference (the filter run again from the start with every
measurement at its exposure time, predicted to the time the measurement arrives), for the
one Kalman filter and the IMM; no delay is the filters' own update to the bit; through the
MissionGuidance (pure and FMI) the lag of the latency is gone."""

import math
import random

import numpy as np
import pytest

from estimators.tracking import delayed
from estimators.tracking.imm import ManoeuvreIMM
from estimators.tracking.target_motion import KinematicFilter
from fmus.guidance import TRACK, MissionGuidanceModel
from quadtrack import simulate_single

H = 1e-3
FRAME = 33  # steps between images
LAG = 50  # steps from an exposure to its arrival: longer than a frame (two on the way)


def history(seed=3, steps=700):
    """Inputs (the UAV's acceleration, held per step) and measurements of e at every frame:
    (exposure step, value)."""
    rng = random.Random(seed)
    inputs = [0.3 * math.sin(0.01 * k) + rng.gauss(0.0, 0.05) for k in range(steps)]
    frames = [(k, 0.2 + 0.1 * math.sin(0.004 * k) + rng.gauss(0.0, 0.01))
              for k in range(FRAME, steps - LAG, FRAME)]  # fmt: skip
    return inputs, frames


def make(kind):
    if kind == "kf":
        f = KinematicFilter(3, 0.05, 0.05)
    else:
        f = ManoeuvreIMM((0.01, 100.0), 0.05, (0.3, 2.0))
    f.reset((0.2, 0.0, 0.0), (0.01, 1.0, 0.3))
    return f


def state(f):
    cov = f.P if isinstance(f, KinematicFilter) else f.covariance()
    return np.array(f.x), np.array(cov)


def reference(kind, inputs, frames, upto, now):
    """The filter with the measurements ``frames[:upto]`` each at its exposure step, predicted
    to step ``now``: what the delayed update must equal."""
    f = make(kind)
    due = dict(frames[:upto])
    for k in range(now):
        f.predict(inputs[k], H)
        if k + 1 in due:  # the state after step k is of time (k + 1) h: exposure step k + 1
            f.update(0, due[k + 1], 1e-4)
    return state(f)


@pytest.mark.parametrize("kind", ["kf", "imm"])
def test_the_closed_form_is_the_filter_run_again_with_each_measurement_at_its_time(kind):
    inputs, frames = history()
    f = make(kind)
    arrivals = {k + LAG: (k, z, n) for n, (k, z) in enumerate(frames)}
    checked = 0
    for k in range(len(inputs)):
        f.predict(inputs[k], H)
        now = k + 1
        if now in arrivals:
            exposed, z, n = arrivals[now]
            since = inputs[exposed:now]  # the steps predicted since the exposure
            if kind == "kf":
                delayed.kinematic_update(f, 0, z, 1e-4, H, since)
            else:
                delayed.imm_update(f, [(0, z, 1e-4)], H, since)
            x, P = state(f)
            x_ref, P_ref = reference(kind, inputs, frames, n + 1, now)
            np.testing.assert_allclose(x, x_ref, rtol=1e-9, atol=1e-12)
            np.testing.assert_allclose(P, P_ref, rtol=1e-7, atol=1e-14)
            checked += 1
    assert checked == len(frames) >= 15
    # and the delay mattered: the measurement applied as if of now is far off the reference
    g = make(kind)
    for k in range(len(inputs)):
        g.predict(inputs[k], H)
        if k + 1 in arrivals:
            g.update(0, arrivals[k + 1][1], 1e-4)
    assert abs(g.x[0] - x_ref[0]) > 1e-3 or abs(g.x[1] - x_ref[1]) > 1e-2


def test_no_delay_is_the_filters_own_update_to_the_bit():
    for kind in ("kf", "imm"):
        a, b = make(kind), make(kind)
        for f in (a, b):
            for u in (0.1, -0.2, 0.05):
                f.predict(u, H)
        a.update(0, 0.25, 1e-4)
        if kind == "kf":
            delayed.kinematic_update(b, 0, 0.25, 1e-4, H, [])
        else:
            delayed.imm_update(b, [(0, 0.25, 1e-4)], H, [])
        assert a.x == b.x


def test_the_input_noise_and_effect_are_the_imms_accumulators():
    f = ManoeuvreIMM((0.01, 100.0), 0.05, (0.3, 2.0))
    f.reset((0.0, 0.0, 0.0), (0.01, 1.0, 0.3))
    us = [0.1 * math.cos(k) for k in range(40)]
    for u in us:
        f.predict(u, H)
    assert delayed.input_effect(us, H) == pytest.approx((f._U0, f._U1), rel=1e-12)
    assert delayed.input_noise(40, H, 0.05) == pytest.approx((f._b00, f._b01, f._b11), rel=1e-12)


# -- through the MissionGuidance ----------------------------------------------------------

A_T = 0.1  # the scripted target's acceleration along x [m/s2]
LATENCY = 0.05


def scripted(latency, timed):
    """The UAV hovers; the target 0.2 m ahead accelerates at A_T along x; the image of
    frame k (exposed at k / 30) reaches the guidance ``latency`` later, with its exposure
    time when ``timed``."""

    def inputs(t):
        frame = int((t - latency) * 30.0 + 1e-9)
        tf = frame / 30.0
        return {
            "x": 8.0, "y": 7.0, "z": 5.0, "visible": True, "in_cca": True, "vis_valid": True,
            "r_cca": 2.4, "vis_frame": frame, "vis_time": tf if timed else -1.0,
            "vis_ex": 0.2 + 0.5 * A_T * tf * tf, "vis_ey": -0.5, "vis_ez": -0.3,
            "vis_dex": A_T * tf, "alt": 5.0, "acc_z": 9.81,
        }  # fmt: skip

    return inputs


START = {"track_nav": 1, "track_mode": 1, "track_start_time": 1.0, "e_h_ramp": 0.0}
OUT = ["phase", "ex", "dex", "ddx_d"]


@pytest.mark.parametrize("model", [0, 1])
def test_through_fmi_the_guidance_estimates_the_present_not_the_exposure(fmu, model):
    """With the exposure time the estimate of e is the target's now (the latency's lag of
    A_T t L = 17 mm at 3.5 s gone); without it, it lags; the pure model gives the same
    bits as the FMU."""
    start = {**START, "kf_target_model": model}
    runs = {timed: simulate_single(fmu("MissionGuidance"), 4.0, inputs=scripted(LATENCY, timed),
                                   outputs=OUT, start_values=start)
            for timed in (True, False)}  # fmt: skip
    for timed, run in runs.items():
        late = run[(run["phase"] == TRACK) & (run["time"] > 3.5)]
        truth = 0.2 + 0.5 * A_T * late["time"] ** 2
        error = np.abs(late["ex"] - truth).max()
        assert (error < 2e-3) if timed else (error > 0.012), (timed, error)
        assert np.allclose(late["ddx_d"], A_T, atol=0.02)
    pure = MissionGuidanceModel(**start)
    inputs = scripted(LATENCY, True)
    for name, value in inputs(0.0).items():
        pure.set(name, value)
    pure.initialize()
    for k in range(4000):
        for name, value in inputs(k * 1e-3).items():
            pure.set(name, value)
        pure.step(k * 1e-3, 1e-3)
    assert pure.ex == runs[True]["ex"][-1] and pure.ddx_d == runs[True]["ddx_d"][-1]
