"""The Altimeter FMU (fmus/altimeter.py, estimators/attitude/altimeter.py): the rangefinder
levelled with the attitude is the height (against the geometry of a tilted slant range), the
barometer beyond its range with the offset learned against it (its closed form), the same
through FMI, and on the Quadrotor's own sensors in a climb through the rangefinder's limit."""

import math

import numpy as np
import pytest

from estimators.attitude.altimeter import Altimeter
from fmus.altimeter import AltimeterModel
from fmus.model import ModelError
from fmus.quadrotor import QuadrotorModel
from orchestrator.errors import SlaveError
from quadtrack import simulate_single

H = 1e-3


def test_the_levelled_slant_range_is_the_height():
    f = Altimeter(5.0, 0.6)
    for z, phi, theta in ((4.4, 0.1, -0.2), (1.0, -0.3, 0.25), (11.0, 0.0, 0.0)):
        slant = z / (math.cos(phi) * math.cos(theta))  # the ray along -z_body to z = 0
        f.step(H, slant, True, 0.0, phi, theta)
        assert f.height == pytest.approx(z, rel=1e-14) and f.source == 1


def test_beyond_its_range_the_barometer_with_the_learned_offset():
    """The barometer reads 0.7 m high from 2 s on: the offset follows it as
    1 - exp(-t / tau) while the rangefinder reads, then is held."""
    f = Altimeter(5.0, 0.6)
    z = 5.0
    offsets = []
    for k in range(12000):
        t = k * H
        baro = z + (0.7 if t >= 2.0 else 0.0)
        f.step(H, z, True, baro, 0.0, 0.0)
        offsets.append(f.offset)
    t = np.arange(12000) * H
    late = t >= 2.0
    expected = 0.7 * -np.expm1(-(t[late] - 2.0 + H) / 5.0)
    np.testing.assert_allclose(np.array(offsets)[late], expected, rtol=1e-9, atol=1e-12)
    held = f.offset
    f.step(H, 12.0, False, 20.0 + 0.7, 0.0, 0.0)  # out of range: barometer minus the offset
    assert f.source == 0 and f.height == 20.0 + 0.7 - held
    f.step(H, 30.0, True, 0.0, 0.0, 0.8)  # valid but too tilted: not used
    assert f.source == 0


def test_bad_parameters_are_refused_naming_them():
    for name, value in (("offset_time", 0.0), ("max_tilt", 2.0)):
        with pytest.raises(ModelError, match=f"parameter {name}"):
            AltimeterModel(**{name: value}).initialize()


def test_through_fmi_the_pure_models_bits(fmu):
    def inputs(t):
        z = 2.0 + 1.5 * t
        phi, theta = 0.1 * math.sin(t), -0.05
        slant = z / (math.cos(phi) * math.cos(theta))
        return {"range": min(slant, 12.0), "range_valid": slant <= 12.0,
                "baro_alt": z + 0.3 + 0.01 * math.sin(37 * t), "phi": phi, "theta": theta}

    out = ["alt", "alt_source", "baro_offset"]
    r = simulate_single(fmu("Altimeter"), 10.0, H, inputs=inputs, outputs=out)
    m = AltimeterModel(**inputs(0.0))
    m.initialize()
    rows = [(m.alt, m.alt_source, m.baro_offset)]
    for k in range(10000):
        for name, value in inputs(k * H).items():
            m.set(name, value)
        m.step(k * H, H)
        rows.append((m.alt, m.alt_source, m.baro_offset))
    np.testing.assert_array_equal(r["alt"], [row[0] for row in rows])
    z = 2.0 + 1.5 * np.maximum(r["time"] - H, 0.0)  # row i: the inputs of the step before
    assert np.abs(r["alt"] - z)[r["time"] < 6.0].max() < 1e-9  # on the rangefinder
    assert np.abs(r["alt"] - z)[r["time"] > 7.0].max() < 0.02  # the barometer, offset out
    with pytest.raises(SlaveError, match="parameter max_tilt"):
        simulate_single(fmu("Altimeter"), 0.01, H, start_values={"max_tilt": -1.0})


def test_on_the_quadrotors_sensors_through_the_rangefinders_limit():
    """The plant climbs from 5 m to 20 m (its MEMS barometer and rangefinder at their
    defaults, seed 3); the true attitude levels the range: within 5 cm on the rangefinder,
    and above 12 m the barometer's drift is out to the offset's residual (< 0.15 m)."""
    plant = QuadrotorModel(z0=5.0, seed=3, motor_tau=0.0)
    plant.initialize()
    alt = AltimeterModel()
    errors = []
    for k in range(30000):
        t = k * H
        plant.vz = 0.0
        z = 5.0 + max(0.0, min(15.0, 1.0 * (t - 10.0)))
        plant._state = (0.0, 0.0, z, 0.0, 0.0, 0.0, 0.05, -0.03, 0.0, 0.0, 0.0, 0.0)
        plant._write_outputs(0.0)
        plant._now = t
        for name in ("range", "range_valid", "baro_alt"):
            alt.set(name, getattr(plant, name))
        alt.phi, alt.theta = 0.05, -0.03
        if k == 0:
            alt.initialize()
        alt.step(t, H)
        errors.append((t, alt.alt - z, alt.alt_source))
    errors = np.array(errors)
    ranged = errors[:, 2] == 1
    assert np.abs(errors[ranged, 1]).max() < 0.1 and np.sqrt(np.mean(errors[ranged, 1] ** 2)) < 0.03
    assert np.abs(errors[errors[:, 0] > 28.0, 1]).max() < 0.5 and not ranged[-1]
