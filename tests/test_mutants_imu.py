"""The MEMS triad's construction where the other tests leave a one-line error unseen
(tools/mutation.py): its FMI parameters, its checks, its draws and constants written out again
from the module docstring (fmus/parts/mems.py) with a generator of the same seed, the Allan
peak against scipy, and the sample clock at its first instant."""

from __future__ import annotations

import math
import random

import pytest
from scipy.optimize import minimize_scalar

from fmus.model import PARAMETER, ModelError, require
from fmus.parts import mems
from fmus.parts.mems import ERRORS, InertialSensor, SampleClock, check_triad, triad_parameters

#: every error non-zero, each a different number (rate, N, bias, B, tau, K, scale, misalignment)
ERRORFUL = (400.0, 3e-3, 0.02, 1.5e-3, 50.0, 2e-4, 0.004, 0.002)


def values(prefix="gyro", numbers=ERRORFUL):
    return {f"{prefix}_{suffix}": v for (suffix, _, _), v in zip(ERRORS, numbers, strict=True)}


def test_the_triads_parameters_are_named_described_and_in_units():
    made = triad_parameters("acc", "accelerometer", ("m/s2", "m/s3/sqrt(Hz)"),
                            "velocity random walk", ERRORFUL)  # fmt: skip
    assert [v.name for v in made] == [
        "acc_rate", "acc_noise_density", "acc_bias", "acc_bias_instability", "acc_bias_time",
        "acc_random_walk", "acc_scale", "acc_misalignment"]  # fmt: skip
    assert all(v.causality == PARAMETER for v in made)
    assert [v.start for v in made] == list(ERRORFUL)
    assert [v.unit for v in made] == ["Hz", "m/s2/sqrt(Hz)", "m/s2", "m/s2", "s",
                                      "m/s3/sqrt(Hz)", "1", "rad"]  # fmt: skip
    assert made[1].description == ("accelerometer: white noise density N (velocity random "
                                   "walk: sigma = N sqrt(rate) per sample)")  # fmt: skip
    assert made[0].description == "accelerometer: output data rate (samples held in between)"
    with pytest.raises(ValueError):  # one default per error, no fewer
        triad_parameters("acc", "accelerometer", ("m/s2", "m/s3"), "vrw", ERRORFUL[:-1])


@pytest.mark.parametrize("suffix, bad, expected", [
    ("rate", 0.0, "a finite number > 0"), ("rate", math.inf, "a finite number > 0"),
    ("bias_time", 0.0, "a finite number > 0"), ("bias_time", math.nan, "a finite number > 0"),
    ("noise_density", -1e-9, "a finite number >= 0"), ("bias", math.inf, "a finite number >= 0"),
    ("misalignment", math.nan, "a finite number >= 0"),
])  # fmt: skip
def test_each_bad_triad_parameter_is_named_with_what_was_expected(suffix, bad, expected):
    given = values() | {f"gyro_{suffix}": bad}
    with pytest.raises(ModelError) as error:
        check_triad(given, "gyro", require)
    assert str(error.value) == f"parameter gyro_{suffix} = {bad}: expected {expected}"
    # at the bound: a rate or a correlation time of 0.5, and every other error of 0, pass
    check_triad(values() | {f"gyro_{suffix}": 0.5 if ">" in expected[-3:] else 0.0}, "gyro",
                require)  # fmt: skip


def test_a_zero_error_is_accepted_and_a_small_rate_or_time_too():
    check_triad(values(numbers=(0.5, 0, 0, 0, 0.5, 0, 0, 0)), "gyro", require)


def test_the_allan_peak_of_a_gauss_markov_process_is_scipys_maximum():
    def f(u):  # the normalised Allan variance of the module's comment
        return -(1.0 / u) * (1.0 - (3.0 - 4.0 * math.exp(-u) + math.exp(-2.0 * u)) / (2.0 * u))

    best = minimize_scalar(f, bounds=(0.5, 5.0), method="bounded", options={"xatol": 1e-10})
    assert best.x == pytest.approx(1.8926, abs=1e-4)
    assert mems.GM_ALLAN_PEAK == pytest.approx(-best.fun, rel=1e-12)
    assert mems.GM_SIGMA_PER_B == pytest.approx(
        math.sqrt(2.0 * math.log(2.0) / math.pi) / math.sqrt(2.0 * -best.fun), rel=1e-12)


@pytest.mark.parametrize("zero", [None, "bias", "scale", "misalignment", "bias_instability"])
def test_the_draws_and_constants_are_the_docstrings(zero):
    numbers = dict(zip((s for s, _, _ in ERRORS), ERRORFUL, strict=True))
    if zero:
        numbers[zero] = 0.0
    N, b, B, tau, K, s, m = (numbers[k] for k in ("noise_density", "bias", "bias_instability",
                                                   "bias_time", "random_walk", "scale",
                                                   "misalignment"))  # fmt: skip
    T = 1.0 / numbers["rate"]
    sensor = InertialSensor(values(numbers=tuple(numbers.values())), "gyro", "seed-7")
    # the docstring's draws, in its order, from a generator of the same seed; an error of zero
    # takes no draw
    rng = random.Random("seed-7")
    bias = [b * rng.gauss() for _ in range(3)] if b else [0.0] * 3
    scale = [s * rng.gauss() for _ in range(3)] if s else [0.0] * 3
    off = [m * rng.gauss() for _ in range(6)] if m else [0.0] * 6
    M = [scale[0], off[0], off[1], off[2], scale[1], off[3], off[4], off[5], scale[2]]
    sigma_g = B * math.sqrt(2.0 * math.log(2.0) / math.pi) / math.sqrt(2.0 * 0.19056932905)
    g0 = [sigma_g * rng.gauss() for _ in range(3)] if B else [0.0] * 3
    a = math.exp(-T / tau)
    assert sensor.turn_on_bias == pytest.approx(bias, rel=1e-15)
    assert sensor.matrix == pytest.approx(M, rel=1e-15)
    assert sensor.state == pytest.approx(g0 + [0.0, 0.0, 0.0], rel=1e-10)
    assert len(sensor.state) == 6 and len(sensor.constants) == 17
    expected = (N / math.sqrt(T), a, sigma_g * math.sqrt(1.0 - a * a), K * math.sqrt(T),
                *bias, *M, 1.0 if (s or m) else 0.0)  # fmt: skip
    # without a bias instability its a is never used (g stays 0): not compared then
    used = [i for i in range(17) if B or i != 1]
    assert [sensor.constants[i] for i in used] == pytest.approx([expected[i] for i in used],
                                                                 rel=1e-10)  # fmt: skip
    assert sensor.rng.getstate() == rng.getstate()  # no other draw: the samples' stream
    assert sensor.reading == (0.0, 0.0, 0.0)  # nothing sampled yet


def test_the_sample_clock_is_due_at_zero_and_then_once_a_period():
    clock = SampleClock(4.0)
    assert [clock.due(t) for t in (-0.5, 0.0, 0.1, 0.25, 0.26, 0.5)] == [
        False, True, False, True, False, True]  # fmt: skip


def test_white_noise_alone_is_pythons_gauss_stream_sample_after_sample():
    # only the white noise: no draw at construction, three per sample, which are those of
    # random.Random.gauss from a generator of the same seed, its spare kept between samples
    N = 3e-3
    sensor = InertialSensor(values(numbers=(400.0, N, 0.0, 0.0, 50.0, 0.0, 0.0, 0.0)), "gyro",
                            "seed-3")  # fmt: skip
    rng, sigma = random.Random("seed-3"), N * math.sqrt(400.0)
    for _ in range(5):
        expected = [x + sigma * rng.gauss() for x in (0.1, -0.2, 0.3)]
        assert sensor.sample(0.1, -0.2, 0.3) == pytest.approx(expected, rel=1e-12, abs=1e-15)
    assert sensor.reading == pytest.approx(expected, rel=1e-12)
