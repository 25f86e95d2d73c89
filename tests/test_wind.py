"""The Wind FMU: parameter checks, the mean wind and the 1-cosine gust against their closed
forms, the Dryden spectra and variances of the turbulence (Welch estimate of a long series of
the pure class), determinism, and the FMU through FMI against the pure class; the force it
makes is the Quadrotor's drag on the air-relative velocity (its closed form, pure and FMI)."""

import math

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from fmus.model import ModelError
from fmus.wind import WindModel, incomplete_gamma_p
from orchestrator.errors import SlaveError
from quadtrack import simulate_single

OUTPUTS = ["wx", "wy", "wz"]
TURBULENCE = dict(sigma_u=1.2, sigma_v=0.9, sigma_w=0.6, L_u=6.0, L_v=4.0, L_w=3.0, V_ref=5.0)


def run_model(stop_time, dt=1e-3, **params):
    """The outputs of the pure class after every step, as arrays (and ``time``)."""
    wind = WindModel(**params)
    wind.initialize()
    n = int(round(stop_time / dt))
    rows = np.empty((n + 1, len(OUTPUTS)))
    rows[0] = [getattr(wind, o) for o in OUTPUTS]
    for k in range(n):
        wind.step(k * dt, dt)
        rows[k + 1] = [getattr(wind, o) for o in OUTPUTS]
    result = {o: rows[:, i] for i, o in enumerate(OUTPUTS)}
    result["time"] = np.arange(n + 1) * dt
    return result


def welch(x, fs, segment):
    """One-sided PSD [unit^2/Hz] by Welch's method: half-overlapping Hann segments, each
    mean-removed, |FFT|^2 averaged, scaled by 1 / (fs sum(w^2)) and doubled off 0 and Nyquist."""
    window = np.hanning(segment)
    starts = range(0, len(x) - segment + 1, segment // 2)
    power = np.zeros(segment // 2 + 1)
    for s in starts:
        piece = x[s : s + segment]
        power += np.abs(np.fft.rfft(window * (piece - piece.mean()))) ** 2
    psd = power / (len(starts) * fs * np.sum(window**2))
    psd[1:-1] *= 2.0
    return np.fft.rfftfreq(segment, 1.0 / fs), psd


def dryden_psd(f, sigma, length, speed, order):
    """The analytic one-sided Dryden PSD per Hz: 2 pi Phi(2 pi f) (MIL-F-8785C forms)."""
    tau = length / speed
    x2 = (2.0 * math.pi * f * tau) ** 2
    if order == 1:
        phi = sigma**2 * (2.0 * tau / math.pi) / (1.0 + x2)
    else:
        phi = sigma**2 * (tau / math.pi) * (1.0 + 3.0 * x2) / (1.0 + x2) ** 2
    return 2.0 * math.pi * phi


def test_fmu_validates(fmu):
    assert validate_fmu(str(fmu("Wind"))) == []


@pytest.mark.parametrize(
    "name, value",
    [("wind_speed", -1.0), ("sigma_u", -0.1), ("sigma_w", math.nan), ("L_v", 0.0),
     ("V_ref", 0.0), ("gust_length", 0.0), ("sigma_v", math.inf),
     ("wind_direction", math.inf), ("gust_amplitude", math.nan)],
)  # fmt: skip
def test_bad_parameter_fails_initialization_naming_it(name, value):
    with pytest.raises(ModelError, match=f"parameter {name}") as error:
        WindModel(**{name: value}).initialize()
    assert error.value.variable == name


def test_bad_parameter_through_fmi_names_it(fmu):
    with pytest.raises(SlaveError, match="parameter L_u"):
        simulate_single(fmu("Wind"), stop_time=0.01, start_values={"L_u": -5.0})


def test_everything_off_is_still_air():
    r = run_model(0.5)
    for name in OUTPUTS:
        assert np.all(r[name] == 0.0)


def test_mean_wind_blows_towards_its_direction():
    speed, chi = 3.0, 2.0
    r = run_model(0.2, wind_speed=speed, wind_direction=chi)
    np.testing.assert_allclose(r["wx"], speed * math.cos(chi), rtol=0, atol=1e-15)
    np.testing.assert_allclose(r["wy"], speed * math.sin(chi), rtol=0, atol=1e-15)
    assert np.all(r["wz"] == 0.0)


def drifting(wind, kft, steps=3000, dt=1e-3):
    """A Quadrotor with its rotors holding the weight level (no thrust tilt) in a steady
    wind: its horizontal velocity after each step (pure class)."""
    from fmus.quadrotor import QuadrotorModel

    w = math.sqrt(0.65 * 9.81 / (4 * 3.13e-5))
    plant = QuadrotorModel(z0=10.0, motor_tau=0.0, kftx=kft, kfty=kft, kftz=kft,
                           w1=w, w2=w, w3=w, w4=w, wind_x=wind[0], wind_y=wind[1])  # fmt: skip
    plant.initialize()
    out = []
    for k in range(steps):
        plant.step(k * dt, dt)
        out.append((plant.vx, plant.vy, plant.acc_x, plant.acc_y))
    return np.array(out)


def test_the_wind_acts_through_the_plants_drag_on_the_air_relative_velocity():
    """A level quadrotor in a steady wind drifts with it: m v' = kft (w - v), so
    v = w (1 - exp(-kft t / m)) (the closed form); the accelerometer reads that drag, and in
    still air nothing moves."""
    kft, wind = 0.2, (3.0, -1.5)
    v = drifting(wind, kft)
    t = np.arange(1, len(v) + 1) * 1e-3
    for i in (0, 1):
        np.testing.assert_allclose(v[:, i], wind[i] * -np.expm1(-kft * t / 0.65), rtol=1e-9)
    # the MEMS accelerometer sees the drag (its bias and noise aside: 3 mg, 0.06 m/s2)
    assert np.mean(v[-500:, 2]) == pytest.approx(kft * (wind[0] - v[-1, 0]) / 0.65, abs=0.05)
    assert np.all(drifting((0.0, 0.0), kft)[:, :2] == 0.0)


def test_one_cosine_gust_against_its_closed_form():
    start, length, amplitude, chi, delta = 0.3, 0.8, 5.0, 0.5, 0.4
    r = run_model(1.5, wind_speed=1.0, wind_direction=chi, gust_start=start,
                  gust_length=length, gust_amplitude=amplitude, gust_direction=delta)  # fmt: skip
    t = r["time"]
    inside = (t >= start) & (t <= start + length)
    g = np.where(inside, 0.5 * amplitude * (1 - np.cos(2 * np.pi * (t - start) / length)), 0.0)
    along, lateral = 1.0 + g * math.cos(delta), g * math.sin(delta)
    wx = along * math.cos(chi) - lateral * math.sin(chi)
    wy = along * math.sin(chi) + lateral * math.cos(chi)
    np.testing.assert_allclose(r["wx"], wx, rtol=0, atol=1e-12)
    np.testing.assert_allclose(r["wy"], wy, rtol=0, atol=1e-12)
    # the peak: amplitude at mid-gust, in the gust's direction chi + delta
    k = int(np.argmax(np.hypot(r["wx"] - math.cos(chi), r["wy"] - math.sin(chi))))
    assert t[k] == pytest.approx(start + length / 2, abs=1e-9)
    peak = (r["wx"][k] - math.cos(chi), r["wy"][k] - math.sin(chi))
    np.testing.assert_allclose(peak, (amplitude * math.cos(chi + delta),
                                      amplitude * math.sin(chi + delta)), atol=1e-12)  # fmt: skip


def test_incomplete_gamma_against_its_finite_sum():
    for n in (1, 2, 3):
        for x in (1e-3, 0.2, 0.9, 1.0, 2.5, 40.0):
            direct = 1 - math.exp(-x) * sum(x**k / math.factorial(k) for k in range(n))
            assert incomplete_gamma_p(n, x) == pytest.approx(direct, rel=1e-9)
    assert incomplete_gamma_p(3, 1e-6) == pytest.approx(1e-18 / 6, rel=1e-5)


def test_turbulence_spectra_and_variances_are_drydens():
    """200 000 samples at 100 Hz (2000 s, >= 300 correlation times): the Welch PSD averaged
    over log-spaced bands from 0.05 to 5 Hz within 20 % of the Dryden PSD, and the variances
    within 10 % of sigma^2."""
    fs = 100.0
    r = run_model(2000.0, dt=1.0 / fs, seed=11, **TURBULENCE)
    chi = 0.0  # the wind axes are the inertial ones: u = wx, v = wy, w = wz
    assert chi == WindModel.variable("wind_direction").start
    edges = np.geomspace(0.05, 5.0, 9)
    for name, sigma, length, order in (
        ("wx", TURBULENCE["sigma_u"], TURBULENCE["L_u"], 1),
        ("wy", TURBULENCE["sigma_v"], TURBULENCE["L_v"], 2),
        ("wz", TURBULENCE["sigma_w"], TURBULENCE["L_w"], 2),
    ):
        series = r[name]
        assert np.var(series) == pytest.approx(sigma**2, rel=0.10), name
        f, psd = welch(series, fs, 4096)
        expected = dryden_psd(f, sigma, length, TURBULENCE["V_ref"], order)
        for lo, hi in zip(edges[:-1], edges[1:]):
            band = (f >= lo) & (f < hi)
            ratio = psd[band].mean() / expected[band].mean()
            assert ratio == pytest.approx(1.0, abs=0.20), (name, lo, hi, ratio)


def test_welch_matches_scipy():
    from scipy import signal

    x = np.random.default_rng(0).standard_normal(20000)
    f, psd = welch(x, 100.0, 1024)
    f_ref, psd_ref = signal.welch(x, 100.0, window="hann", nperseg=1024)
    np.testing.assert_allclose(f, f_ref)
    # numpy's hanning is the symmetric window, scipy's the periodic one: within 1 %
    assert np.mean(psd[1:-1]) == pytest.approx(np.mean(psd_ref[1:-1]), rel=1e-2)


def test_turbulence_is_reproduced_by_its_seed_and_exact_at_any_step():
    a = run_model(1.0, seed=3, **TURBULENCE)
    b = run_model(1.0, seed=3, **TURBULENCE)
    c = run_model(1.0, seed=4, **TURBULENCE)
    for name in OUTPUTS:
        np.testing.assert_array_equal(a[name], b[name])
    assert not np.array_equal(a["wx"], c["wx"])
    # exact discretization: the lag-one correlation at 1 ms is that of the continuous process
    tau_u = TURBULENCE["L_u"] / TURBULENCE["V_ref"]
    r = run_model(300.0, dt=0.05, seed=5, **TURBULENCE)["wx"]
    lag1 = np.corrcoef(r[:-1], r[1:])[0, 1]
    assert lag1 == pytest.approx(math.exp(-0.05 / tau_u), abs=0.01)


def test_fmu_matches_the_pure_class(fmu):
    params = dict(TURBULENCE, wind_speed=3.0, wind_direction=0.7, gust_start=0.1,
                  gust_length=0.2, gust_amplitude=2.0, gust_direction=-0.3, seed=9)  # fmt: skip
    r = simulate_single(fmu("Wind"), stop_time=0.5, step=1e-3, start_values=params,
                        outputs=OUTPUTS)  # fmt: skip
    p = run_model(0.5, **params)
    for name in OUTPUTS:
        np.testing.assert_allclose(r[name], p[name], rtol=0, atol=1e-12, err_msg=name)
    assert np.ptp(r["wz"]) > 0.0  # the turbulence is on


def test_paper_wind_config_adds_the_wind_to_the_paper_system():
    from pathlib import Path

    from quadtrack.project import load

    config = Path(__file__).resolve().parents[1] / "configs" / "paper_wind.yaml"
    system = load(str(config))
    pairs = {(c.source.component + "." + c.source.name, c.target.component + "." + c.target.name)
             for c in system.connections}  # fmt: skip
    for axis in "xyz":
        assert (f"wind.w{axis}", f"uav.wind_{axis}") in pairs
    assert len(system.connections) == len(load(str(config.parent / "paper.yaml")).connections) + 3


def test_through_fmi_the_quadrotor_drifts_with_the_wind_as_the_pure_class(fmu):
    w = math.sqrt(0.65 * 9.81 / (4 * 3.13e-5))
    start = {"z0": 10.0, "motor_tau": 0.0}
    inputs = {"w1": w, "w2": w, "w3": w, "w4": w, "wind_x": 3.0, "wind_y": -1.5}
    r = simulate_single(fmu("Quadrotor"), stop_time=3.0, step=1e-3, start_values=start,
                        inputs=inputs, outputs=["vx", "vy"])  # fmt: skip
    pure = drifting((3.0, -1.5), 0.2)
    np.testing.assert_array_equal(r["vx"][1:], pure[:, 0])
    np.testing.assert_array_equal(r["vy"][1:], pure[:, 1])
