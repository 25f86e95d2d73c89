"""The manoeuvre-adaptive tracker (estimators/tracking/imm.py) against a second
implementation (filterpy's IMMEstimator on the same data, one predict per frame), the
switching probabilities against the matrix exponential of the chain's generator, and that it
adapts: against the single filter on a manoeuvring and on a constant-velocity truth."""

import math
import random

import numpy as np
import pytest
from filterpy.kalman import IMMEstimator, KalmanFilter
from scipy.linalg import expm

from estimators.tracking.imm import ManoeuvreIMM, switching
from estimators.tracking.target_motion import KinematicFilter, input_gain, process_noise

H, STEPS = 1e-3, 33  # the guidance's step, steps per camera frame
Q_PSD, SIGMA_U, SOJOURN = (0.005, 2.0), 0.05, (10.0, 2.0)


def _frame_model(q):
    """Over one frame of STEPS steps of H: F^n, the accumulated process noise
    sum_k F^k Q(h) F^kT, and the matrix that maps the per-step inputs to the state."""
    F = np.array([[1.0, H, H * H / 2], [0.0, 1.0, H], [0.0, 0.0, 1.0]])
    Q = np.array(process_noise(3, H, q, SIGMA_U))
    G = np.array(input_gain(3, H))
    acc, inputs = np.zeros((3, 3)), np.zeros((3, STEPS))
    for k in range(STEPS):
        acc = F @ acc @ F.T + Q
        inputs[:, k] = np.linalg.matrix_power(F, STEPS - 1 - k) @ G
    return np.linalg.matrix_power(F, STEPS), acc, inputs


def _filterpy_imm(x0, std, r):
    dim_z = len(r)
    filters = []
    for q in Q_PSD:
        kf = KalmanFilter(dim_x=3, dim_z=dim_z, dim_u=3)
        kf.F, kf.Q, _ = _frame_model(q)
        kf.B = np.eye(3)
        kf.H = np.eye(3)[:dim_z]
        kf.R = np.diag(r)
        kf.x = np.array(x0, dtype=float).reshape(3, 1)
        kf.P = np.diag(np.square(std))
        filters.append(kf)
    mu = np.array(SOJOURN) / sum(SOJOURN)
    return IMMEstimator(filters, mu, np.array(switching(STEPS * H, SOJOURN)))


def _manoeuvring_truth(seconds, seed, kind="stop-and-go"):
    """Relative position e of a target whose acceleration jumps (+1 m/s2 for 1.2 s, 0 for
    4.8 s, -1 for 1.2 s, 0 for 1.8 s: the stop-and-go of motion 3 along one axis), or is 0
    (a constant relative velocity), the UAV accelerating at 0.5 sin t, measured with noise
    (input 0.05 m/s2 per step, position 1 cm per frame). Rows: (u measured, e, e', a_t,
    z or nan) per step."""
    rng = random.Random(seed)
    e, de, rows = 0.5, 0.2, []
    for k in range(int(round(seconds / H))):
        t = k * H
        phase = t % 9.0
        a_t = 0.0
        if kind == "stop-and-go":
            a_t = 1.0 if phase < 1.2 else (-1.0 if 6.0 <= phase < 7.2 else 0.0)
        a_uav = 0.5 * math.sin(t)
        e += de * H + 0.5 * (a_t - a_uav) * H * H  # exact for the held accelerations
        de += (a_t - a_uav) * H
        z = e + rng.gauss(0.0, 0.01) if k % STEPS == STEPS - 1 else math.nan
        rows.append((-(a_uav + rng.gauss(0.0, SIGMA_U)), e, de, a_t, z))
    return np.array(rows)


def test_the_imm_is_filterpys_imm_estimator_on_the_same_data():
    """1 kHz predictions with a new input every step, a position every 33 steps, through
    stop-and-go manoeuvres (the model probabilities swing): the hand-written IMM and
    filterpy's IMMEstimator, which predicts each frame in one step (F^33, the accumulated
    input and process noise), agree to rounding after every frame: estimate, covariance and
    model probabilities."""
    rows = _manoeuvring_truth(20.0, seed=2)
    x0, std = [0.5, 0.2, 0.0], [0.01, 1.0, 0.3]
    ours = ManoeuvreIMM(Q_PSD, SIGMA_U, SOJOURN)
    ours.reset(x0, std)
    ref = _filterpy_imm(x0, std, [0.01**2])
    inputs = _frame_model(Q_PSD[0])[2]
    frame_inputs, swings = [], []
    for u, _, _, _, z in rows:
        ours.predict(u, H)
        frame_inputs.append(u)
        if math.isnan(z):
            continue
        ref.predict(u=(inputs @ np.array(frame_inputs)).reshape(3, 1))
        ref.update(np.array([[z]]))
        ours.update(0, z, 0.01**2)
        frame_inputs = []
        np.testing.assert_allclose(ours.x, ref.x.ravel(), rtol=1e-8, atol=1e-11)
        np.testing.assert_allclose(ours.covariance(), ref.P, rtol=1e-6, atol=1e-13)
        np.testing.assert_allclose(ours.mu, ref.mu, rtol=1e-7, atol=1e-10)
        swings.append(ours.mu[1])
    assert min(swings) < 0.05 and max(swings) > 0.9  # both models took over in turn


def test_two_scalar_updates_are_filterpys_joint_measurement():
    """The vision's e and e' of one frame, applied one after the other, are one IMM cycle:
    filterpy's IMMEstimator with the two-dimensional measurement."""
    x0, std = [0.3, 0.1, 0.0], [0.05, 0.5, 0.3]
    ours = ManoeuvreIMM(Q_PSD, SIGMA_U, SOJOURN)
    ours.reset(x0, std)
    ref = _filterpy_imm(x0, std, [0.02**2, 0.1**2])
    inputs = _frame_model(Q_PSD[0])[2]
    rng = random.Random(4)
    for _ in range(40):
        us = [rng.gauss(0.0, 0.3) for _ in range(STEPS)]
        for u in us:
            ours.predict(u, H)
        z = (rng.gauss(0.3, 0.1), rng.gauss(0.1, 0.3))
        ref.predict(u=(inputs @ np.array(us)).reshape(3, 1))
        ref.update(np.array(z).reshape(2, 1))
        ours.update(0, z[0], 0.02**2)
        ours.update(1, z[1], 0.1**2)
        np.testing.assert_allclose(ours.x, ref.x.ravel(), rtol=1e-8, atol=1e-11)
        np.testing.assert_allclose(ours.covariance(), ref.P, rtol=1e-6, atol=1e-13)
        np.testing.assert_allclose(ours.mu, ref.mu, rtol=1e-7, atol=1e-10)


@pytest.mark.parametrize("dt", [1e-3, 0.033, 0.5, 30.0])
def test_the_switching_probabilities_are_the_chains_matrix_exponential(dt):
    a, b = 1.0 / SOJOURN[0], 1.0 / SOJOURN[1]
    generator = np.array([[-a, a], [b, -b]])
    np.testing.assert_allclose(switching(dt, SOJOURN), expm(generator * dt), rtol=1e-12)


def _rms_errors(filt, rows):
    """RMS error of (e, e', a_t) after the first 5 s (the filter started at the truth)."""
    filt.reset([rows[0, 1], rows[0, 2], 0.0], [0.01, 1.0, 0.3])
    errors = []
    for k, (u, e, de, a_t, z) in enumerate(rows):
        filt.predict(u, H)
        if not math.isnan(z):
            filt.update(0, z, 0.01**2)
        if k * H >= 5.0:
            errors.append((filt.x[0] - e, filt.x[1] - de, filt.x[2] - a_t))
    return np.sqrt(np.mean(np.square(errors), axis=0))


@pytest.mark.parametrize("seed", [1, 3])
def test_it_adapts_lower_error_on_manoeuvres_and_none_higher_on_a_steady_target(seed):
    """The IMM against the single filter of paper.yaml (kf_jerk_psd 0.05), both told the
    same noises, on the same data: on the stop-and-go truth lower errors of the relative
    position, velocity (the controller's errors; about 0.78 and 0.8 of the single filter's)
    and acceleration (its feedforward; about 0.94); at a constant relative velocity all three
    lower (0.65-0.93: the quiet model's a_t is steadier than the single filter's)."""
    single = KinematicFilter(3, 0.05, SIGMA_U)
    imm = ManoeuvreIMM(Q_PSD, SIGMA_U, SOJOURN)
    moving = _manoeuvring_truth(40.0, seed)
    s, i = _rms_errors(single, moving), _rms_errors(imm, moving)
    assert i[0] < 0.85 * s[0] and i[1] < 0.9 * s[1] and i[2] < 1.0 * s[2], (s, i)
    steady = _manoeuvring_truth(40.0, seed, kind="steady")
    s, i = _rms_errors(single, steady), _rms_errors(imm, steady)
    assert np.all(i < s), (s, i)


def test_a_bad_model_set_is_refused():
    with pytest.raises(ValueError, match="expected two each"):
        ManoeuvreIMM((0.1,), 0.05, (10.0, 1.0))
    with pytest.raises(ValueError, match="expected times > 0"):
        ManoeuvreIMM((0.1, 1.0), 0.05, (10.0, 0.0))
