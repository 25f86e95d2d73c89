"""The GPS receiver (fmus/parts/gps.py): its rate holds the plant's GPS samples, its drift is
the Gauss-Markov process it says (variance and correlation time of a long record against the
closed form), through FMI the pure class's bits, and nothing else changes."""

import math

import numpy as np
import pytest

from fmus.model import ModelError
from fmus.quadrotor import QuadrotorModel
from quadtrack import simulate_single

GPS = ["gps_x", "gps_y", "gps_z", "gps_vx", "gps_vy", "gps_vz"]
HOVER = math.sqrt(0.65 * 9.81 / (4 * 3.13e-5))
BASE = {"z0": 3.0, "motor_tau": 0.0, "seed": 4, "gps_pos_noise": 0.02, "gps_vel_noise": 0.05,
        "w1": HOVER, "w2": HOVER, "w3": HOVER, "w4": HOVER}  # fmt: skip


def run(steps, dt=1e-3, names=GPS + ["x", "imu_phi", "alt"], **values):
    p = QuadrotorModel(**{**BASE, **values})
    p.initialize()
    rows = [[getattr(p, n) for n in names]]
    for k in range(steps):
        p.step(k * dt, dt)
        rows.append([getattr(p, n) for n in names])
    return np.array(rows)


def test_the_rate_holds_the_samples_of_its_instants_and_changes_nothing_else():
    every, held = run(1000), run(1000, gps_rate=5.0)
    instants = np.arange(0, 1001, 200)  # every 0.2 s
    for i in range(6):
        np.testing.assert_array_equal(held[instants, i], every[instants, i])
        for a, b in zip(instants[:-1], instants[1:]):
            assert np.all(held[a:b, i] == held[a, i])
    np.testing.assert_array_equal(held[:, 6:], every[:, 6:])  # truth and the other sensors


def test_the_drift_is_a_gauss_markov_process_of_its_sigma_and_time():
    """4000 s sampled at 1 Hz (the receiver's rate), no white noise: the sample variance is
    sigma^2 and the lag-k autocorrelation exp(-k / tau) (100 s), within their scatter."""
    values = {"gps_pos_noise": 0.0, "gps_rate": 1.0, "gps_drift": 1.5, "gps_drift_z": 3.0,
              "gps_drift_time": 100.0}  # fmt: skip
    p = QuadrotorModel(**{**BASE, **values, "z0": 0.0, "w1": 0.0, "w2": 0.0, "w3": 0.0,
                          "w4": 0.0})  # fmt: skip
    p.initialize()
    drift = []
    for k in range(4000):
        p.step(float(k), 1.0)  # resting on the ground: the truth is 0
        drift.append((p.gps_x, p.gps_y, p.gps_z))
    drift = np.array(drift)
    # an AR(1) record of N samples and correlation time tau scatters its variance by about
    # sqrt(2 tau / N) = 22 %
    assert np.var(drift[:, :2]) == pytest.approx(1.5**2, rel=0.35)
    assert np.var(drift[:, 2]) == pytest.approx(3.0**2, rel=0.45)
    x = drift[:, 0] - drift[:, 0].mean()
    for lag in (10, 50):
        rho = np.dot(x[:-lag], x[lag:]) / np.dot(x, x)
        assert rho == pytest.approx(math.exp(-lag / 100.0), abs=0.12)


def test_through_fmi_the_pure_class(fmu):
    values = {**BASE, "gps_rate": 10.0, "gps_drift": 1.5, "gps_drift_z": 3.0}
    rotors = {k: values.pop(k) for k in ("w1", "w2", "w3", "w4")}
    r = simulate_single(fmu("Quadrotor"), 1.0, 1e-3, start_values=values, inputs=rotors,
                        outputs=GPS)  # fmt: skip
    pure = run(1000, names=GPS, gps_rate=10.0, gps_drift=1.5, gps_drift_z=3.0)
    for i, name in enumerate(GPS):
        np.testing.assert_array_equal(r[name], pure[:, i])
    assert np.abs(r["gps_x"]).max() > 0.05  # the drift is on (metres, not the 2 cm noise)
    with pytest.raises(ModelError, match="parameter gps_drift_time"):
        QuadrotorModel(gps_drift_time=0.0).initialize()
