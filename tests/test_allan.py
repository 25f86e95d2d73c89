"""The MEMS gyroscope and accelerometer against their datasheet numbers, through an Allan
analysis of a static record (docs/sensors.md, "Checked against"): the overlapping Allan
deviation is computed by allantools (independent of the generator), pooled over the three
axes, and compared with the noise density N (ARW, VRW: ADEV(1 s) = N), the bias instability B
(the Gauss-Markov hump's peak at 0.664 B) and the analytic Allan variance of the whole model.
The records are long in simulated time but sampled slowly where the long taus are looked at:
the noise density sets the per-sample sigma at any rate (sigma = N sqrt(rate)).
"""

import math

import allantools
import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from fmus.parts.mems import (
    FLICKER_FLOOR,
    GM_ALLAN_PEAK,
    GM_SIGMA_PER_B,
    InertialSensor,
)
from fmus.parts.sensors import ACC_BMI088, GYRO_BMI088, PARAMETERS

DEFAULTS = {v.name: v.start for v in PARAMETERS}
G = 9.81


def record(prefix, rate, seconds, seed="allan", **changes):
    """A static record of the sensor ``prefix`` ("gyro" or "acc") at its defaults (with
    ``changes``, names without the prefix), sampled at ``rate``: shape (n, 3)."""
    values = dict(DEFAULTS)
    values[f"{prefix}_rate"] = rate
    values.update({f"{prefix}_{k}": v for k, v in changes.items()})
    sensor = InertialSensor(values, prefix, f"{prefix}-{seed}")
    truth = (0.0, 0.0, 0.0) if prefix == "gyro" else (0.0, 0.0, G)
    sample = sensor.sample
    rows = np.array([sample(*truth) for _ in range(int(rate * seconds))])
    rows -= np.mean(rows, axis=0)  # the turn-on bias and the scale factor: no Allan effect
    return rows


def pooled_adev(rows, rate, taus):
    """The overlapping Allan deviation at ``taus``, its variance averaged over the axes."""
    variances = []
    for axis in range(3):
        t, adev, _, _ = allantools.oadev(rows[:, axis], rate=rate, data_type="freq", taus=taus)
        variances.append(adev**2)
    return t, np.sqrt(np.mean(variances, axis=0))


def model_avar(tau, N, B, tau_c, K=0.0):
    """The analytic Allan variance of white noise N, a Gauss-Markov bias of instability B and
    correlation time tau_c, and a random walk K (IEEE Std 952 terms; the Gauss-Markov's
    from its autocorrelation)."""
    sigma = GM_SIGMA_PER_B * B
    u = tau / tau_c
    gm = 2.0 * sigma**2 / u * (1.0 - (3.0 - 4.0 * np.exp(-u) + np.exp(-2.0 * u)) / (2.0 * u))
    return N**2 / tau + gm + K**2 * tau / 3.0


def test_the_gauss_markov_constants_match_an_independent_maximisation():
    f = lambda u: (1 / u) * (1 - (3 - 4 * np.exp(-u) + np.exp(-2 * u)) / (2 * u))  # noqa: E731
    peak = minimize_scalar(lambda u: -f(u), bounds=(0.5, 5.0), method="bounded",
                           options={"xatol": 1e-10})  # fmt: skip
    assert peak.x == pytest.approx(1.8926, abs=1e-3)
    assert GM_ALLAN_PEAK == pytest.approx(f(peak.x), rel=1e-9)
    assert FLICKER_FLOOR == pytest.approx(0.6643, abs=1e-4)
    assert GM_SIGMA_PER_B * math.sqrt(2 * f(peak.x)) == pytest.approx(FLICKER_FLOOR, rel=1e-12)


@pytest.mark.parametrize("prefix, datasheet", [("gyro", GYRO_BMI088), ("acc", ACC_BMI088)])
def test_the_noise_density_is_the_allan_deviation_at_one_second(prefix, datasheet):
    """200 s at the sensor's own 1 kHz: ADEV(1 s) = N (angle / velocity random walk), and
    the short taus follow the white noise's -1/2 slope."""
    rows = record(prefix, 1000.0, 200.0)
    N = datasheet[1]
    taus, adev = pooled_adev(rows, 1000.0, [0.01, 0.1, 1.0])
    assert adev[2] == pytest.approx(N, rel=0.08)
    assert adev == pytest.approx(N / np.sqrt(taus), rel=0.08)


@pytest.mark.parametrize(
    "prefix, datasheet, seconds",
    [("gyro", GYRO_BMI088, 12000.0), ("acc", ACC_BMI088, 4000.0)],
)
def test_the_bias_instability_floor_is_the_datasheets(prefix, datasheet, seconds):
    """A long static record at 2 Hz: the Allan deviation follows the model's analytic curve,
    and the bias-instability hump, with the white noise taken off, peaks at 0.664 B (the
    datasheet's B: 5 deg/h for the gyroscope, 0.1 mg for the accelerometer)."""
    rate = 2.0
    rows = record(prefix, rate, seconds)
    N, B, tau_c = datasheet[1], datasheet[3], datasheet[4]
    taus = np.geomspace(1.0, seconds / 10.0, 25)
    taus, adev = pooled_adev(rows, rate, taus)
    confident = taus <= seconds / 20.0  # at least 20 clusters: within about 20 %
    expected = np.sqrt(model_avar(taus, N, B, tau_c))
    assert adev[confident] == pytest.approx(expected[confident], rel=0.25)
    # the hump where the white noise no longer hides it (tau >= tau_c / 3)
    hump = np.sqrt(np.clip(adev**2 - N**2 / taus, 0.0, None))[taus >= tau_c / 3.0]
    assert np.max(hump) / FLICKER_FLOOR == pytest.approx(B, rel=0.25)
    peak = taus[taus >= tau_c / 3.0][np.argmax(hump)]
    assert 0.7 * tau_c < peak < 4.0 * tau_c  # the hump at 1.89 tau_c


def test_the_rate_random_walk_rises_as_the_square_root_of_tau():
    """The random walk K alone (white noise and bias instability off): ADEV = K sqrt(tau/3)."""
    K = 2e-5
    rows = record("gyro", 2.0, 4000.0, noise_density=0.0, bias_instability=0.0, random_walk=K)
    taus, adev = pooled_adev(rows, 2.0, [10.0, 30.0, 100.0, 300.0])
    assert adev == pytest.approx(K * np.sqrt(taus / 3.0), rel=0.25)


def test_the_turn_on_bias_scale_and_misalignment_are_drawn_once_with_their_sigmas():
    """Over many seeds the turn-on biases and the matrix M spread with the parameters'
    sigmas, and the reading of a constant input is (I + M) x + b0 (no noise, no drift)."""
    quiet = {"noise_density": 0.0, "bias_instability": 0.0}
    values = dict(DEFAULTS, **{f"gyro_{k}": v for k, v in quiet.items()})
    sensors = [InertialSensor(values, "gyro", f"gyro-{seed}") for seed in range(400)]
    biases = np.array([s.turn_on_bias for s in sensors])
    matrices = np.array([s.matrix for s in sensors]).reshape(-1, 3, 3)
    assert np.std(biases) == pytest.approx(GYRO_BMI088[2], rel=0.08)
    assert np.std(matrices[:, [0, 1, 2], [0, 1, 2]]) == pytest.approx(GYRO_BMI088[6], rel=0.1)
    assert np.std(matrices[:, [0, 1, 2], [1, 2, 0]]) == pytest.approx(GYRO_BMI088[7], rel=0.1)
    x = np.array([0.3, -0.2, 1.1])
    s = sensors[7]
    expected = (np.eye(3) + matrices[7]) @ x + biases[7]
    assert np.allclose(s.sample(*x), expected, rtol=0, atol=1e-15)
    assert np.allclose(s.sample(*x), expected, rtol=0, atol=1e-15)  # constant: no drift
