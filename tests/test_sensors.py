"""The Quadrotor's MEMS sensors (fmus/parts/sensors.py): the existing outputs unchanged to the
bit, the truth when every error is zero, one generator per sensor, sample and hold at each
rate, the magnetometer and the rangefinder against independent geometry (scipy), and through
FMI on the built FMU."""

import hashlib
import math
import struct

import numpy as np
import pytest
from fmpy import read_model_description
from scipy.spatial.transform import Rotation

from fmus.parts.sensors import ACC_BMI088, GYRO_BMI088, PARAMETERS
from fmus.quadrotor import QuadrotorModel
from orchestrator.errors import SlaveError
from quadtrack import simulate_single

M, G, B = 0.65, 9.81, 3.13e-5
W = math.sqrt(M * G / (4 * B))
#: the Quadrotor's outputs before the MEMS sensors, in their order
IDEAL = (
    "x y z vx vy vz phi theta psi p q r phi_dot theta_dot psi_dot w1_actual w2_actual "
    "w3_actual w4_actual U1 on_ground gps_x gps_y gps_z gps_vx gps_vy gps_vz imu_phi "
    "imu_theta imu_psi imu_p imu_q imu_r imu_psi_dot alt imu_ax imu_ay imu_az"
).split()
#: sha256 of those outputs over the run of _fingerprint, taken at commit 754d6a1 (before the
#: MEMS sensors existed)
IDEAL_FINGERPRINT = "0701ec69c205018218011c8bcb8a06375a66920d8c149349b32868e5a1a67b54"
MEMS_OFF = {
    f"{prefix}_{name}": 0.0
    for prefix in ("gyro", "acc")
    for name in ("noise_density", "bias", "bias_instability", "random_walk", "scale",
                 "misalignment")
} | {"mag_noise": 0.0, "mag_hard_iron": 0.0, "baro_noise": 0.0, "baro_drift": 0.0,
     "range_noise": 0.0}  # fmt: skip
MEMS = ["gyro_x", "gyro_y", "gyro_z", "acc_x", "acc_y", "acc_z", "mag_x", "mag_y", "mag_z",
        "baro_alt", "range", "range_valid"]  # fmt: skip


def _manoeuvre(steps=400, **values):
    """The plant with every idealized sensor noisy, GPS garbage from 0.25 s, a manoeuvre with
    roll, pitch and yaw torques; the model after each step (a generator)."""
    values = {"z0": 2.0, "seed": 11, "gps_pos_noise": 0.02, "gps_vel_noise": 0.02,
              "imu_att_noise": 1e-3, "imu_rate_noise": 5e-3, "alt_noise": 0.02,
              "imu_acc_noise": 0.05, "gps_denied_from": 0.25, "gps_denied_mode": 1,
              "motor_tau": 0.0, "kftx": 5.567e-4, "kfty": 5.567e-4, "kftz": 6.354e-4,
              "w1": W, "w2": W, "w3": W, "w4": W} | values  # fmt: skip
    p = QuadrotorModel(**values)
    p.initialize()
    yield p
    for k in range(steps):
        t = k * 1e-3
        p.w1, p.w2 = W * (1 + 0.05 * math.sin(9 * t)), W * 1.03
        p.w3, p.w4 = W * (1 - 0.05 * math.sin(9 * t)), W * 0.99
        p.step(t, 1e-3)
        yield p


def _fingerprint(**values) -> str:
    digest = hashlib.sha256()
    for p in _manoeuvre(**values):
        digest.update(struct.pack(f"<{len(IDEAL)}d", *(float(getattr(p, n)) for n in IDEAL)))
    return digest.hexdigest()


@pytest.mark.parametrize("values", [{}, MEMS_OFF], ids=["MEMS defaults", "MEMS errors zero"])
def test_the_idealized_outputs_are_todays_to_the_bit(values):
    """The outputs that existed before the MEMS sensors, over a noisy manoeuvre with GPS
    garbage, hash to what they were then, whatever the new sensors' parameters."""
    assert _fingerprint(**values) == IDEAL_FINGERPRINT


def test_with_every_error_zero_each_sensor_reads_the_truth():
    """At each sensor's sample instants (ms index n: the gyroscope and accelerometer every
    step, the rangefinder every 10th, the barometer every 20th)."""
    for n, p in enumerate(_manoeuvre(steps=200, imu_acc_noise=0.0, **MEMS_OFF)):
        assert (p.gyro_x, p.gyro_y, p.gyro_z) == (p.p, p.q, p.r)
        assert (p.acc_x, p.acc_y, p.acc_z) == (p.imu_ax, p.imu_ay, p.imu_az)
        if n % 20 == 0:
            assert p.baro_alt == p.z
        if n % 10 == 0:
            tilt = math.cos(p.phi) * math.cos(p.theta)
            assert p.range == pytest.approx(p.z / tilt, rel=1e-15) and p.range_valid


def test_the_magnetometer_reads_the_earth_field_in_the_body_frame():
    """Against scipy's rotation of the field (a second method): R^T m_I at a tilted, yawed
    attitude, with declination and inclination."""
    D, I, F = 0.4, 1.1, 48e-6
    p = QuadrotorModel(z0=3.0, phi0=0.3, theta0=-0.2, psi0=2.0, mag_declination=D,
                       mag_inclination=I, mag_field=F, mag_noise=0.0, mag_hard_iron=0.0)
    p.initialize()  # fmt: skip
    field = F * np.array([math.cos(I) * math.cos(D), math.cos(I) * math.sin(D), -math.sin(I)])
    R = Rotation.from_euler("ZYX", [2.0, -0.2, 0.3])  # R = Rz(psi) Ry(theta) Rx(phi)
    assert np.allclose((p.mag_x, p.mag_y, p.mag_z), R.inv().apply(field), rtol=0, atol=1e-18)
    heading = math.atan2(field[1], field[0])
    assert heading == pytest.approx(D)  # the declination is the horizontal field's angle


def test_the_rangefinder_reads_the_slant_range_within_its_limits():
    p = QuadrotorModel(z0=3.0, phi0=0.25, theta0=-0.15, range_noise=0.0)
    p.initialize()
    assert p.range == pytest.approx(3.0 / (math.cos(0.25) * math.cos(0.15)), rel=1e-14)
    high = QuadrotorModel(z0=15.0, range_noise=0.0)
    high.initialize()
    assert not high.range_valid and high.range == 12.0  # the limit it saturates at
    grounded = QuadrotorModel(z0=0.0, range_noise=0.0)
    grounded.initialize()
    assert not grounded.range_valid  # below the minimum range


def test_each_sensor_samples_and_holds_at_its_rate():
    changes = {}
    previous = None
    for p in _manoeuvre(steps=200):
        now = tuple(getattr(p, n) for n in MEMS[:11])
        if previous is not None:
            for name, a, b in zip(MEMS, previous, now):
                changes[name] = changes.get(name, 0) + (a != b)
        previous = now
    assert changes["gyro_x"] == changes["acc_z"] == 200  # 1 kHz: every step
    assert changes["mag_x"] == 20 and changes["range"] == 20  # 100 Hz
    assert changes["baro_alt"] == 10  # 50 Hz


def test_each_sensor_draws_from_its_own_generator():
    """Changing one sensor's errors changes its outputs only; a new seed changes them all."""
    base = [[getattr(p, n) for n in MEMS] for p in _manoeuvre(steps=100)]
    gyro = [[getattr(p, n) for n in MEMS] for p in _manoeuvre(steps=100, gyro_bias=0.1)]
    again = [[getattr(p, n) for n in MEMS] for p in _manoeuvre(steps=100)]
    other = [[getattr(p, n) for n in MEMS] for p in _manoeuvre(steps=100, seed=12)]
    assert base == again
    base, gyro, other = np.array(base, float), np.array(gyro, float), np.array(other, float)
    changed = [n for i, n in enumerate(MEMS) if not np.array_equal(base[:, i], gyro[:, i])]
    assert changed == ["gyro_x", "gyro_y", "gyro_z"]
    assert all(not np.array_equal(base[:, i], other[:, i]) for i in range(10))


def test_the_defaults_are_no_better_than_a_calibrated_consumer_imu():
    """The floors a calibrated consumer MEMS IMU keeps: accelerometer residual bias >= 3 mg,
    gyro turn-on bias >= 0.1 deg/s, gyro bias instability >= 5 deg/h; the noise densities are
    the BMI088's."""
    defaults = {v.name: v.start for v in PARAMETERS}
    deg = math.pi / 180
    assert defaults["acc_bias"] >= 3e-3 * 9.80665 - 1e-12
    assert defaults["gyro_bias"] >= 0.1 * deg
    assert defaults["gyro_bias_instability"] >= 5 * deg / 3600 - 1e-15
    assert defaults["gyro_noise_density"] == pytest.approx(0.014 * deg)
    assert defaults["acc_noise_density"] == pytest.approx(190e-6 * 9.80665)
    assert (GYRO_BMI088[0], ACC_BMI088[0]) == (defaults["gyro_rate"], defaults["acc_rate"])


def test_the_fmu_has_the_sensors_with_units_and_reads_g_at_rest(fmu):
    path = fmu("Quadrotor")
    units = {v.name: v.unit for v in read_model_description(str(path)).modelVariables}
    assert units["gyro_x"] == "rad/s" and units["acc_z"] == "m/s2" and units["mag_x"] == "T"
    assert units["gyro_noise_density"] == "rad/s/sqrt(Hz)" and units["baro_alt"] == "m"
    r = simulate_single(path, stop_time=2.0, start_values={"z0": 0.0, "seed": 4},
                        outputs=["acc_x", "acc_y", "acc_z", "gyro_x", "range_valid"])
    # at rest: g up plus the errors, within a few sigma of the white noise and the bias
    sigma = ACC_BMI088[1] * math.sqrt(1000.0)
    assert abs(np.mean(r["acc_z"]) - G) < 3 * ACC_BMI088[2] + 0.01 * G
    assert np.std(r["acc_x"]) == pytest.approx(sigma, rel=0.1)
    assert np.std(r["gyro_x"]) == pytest.approx(GYRO_BMI088[1] * math.sqrt(1000.0), rel=0.1)
    assert not r["range_valid"].any()  # on the ground: below the minimum range


@pytest.mark.parametrize("name, value", [("gyro_rate", 0.0), ("acc_bias", -1.0),
                                         ("range_min", 20.0), ("baro_drift_time", 0.0)])
def test_a_bad_sensor_parameter_fails_initialization_naming_it(fmu, name, value):
    with pytest.raises(SlaveError, match=f"parameter {name} = "):
        simulate_single(fmu("Quadrotor"), stop_time=0.01, start_values={name: value})


_MEMS_RUN = """
import hashlib, struct, sys
sys.path.insert(0, sys.argv[1])
from fmus.kernels import mems
from tests.test_sensors import MEMS, _manoeuvre
digest = hashlib.sha256()
for p in _manoeuvre(steps=300):
    digest.update(struct.pack("<11d", *(float(getattr(p, n)) for n in MEMS[:11])))
print(mems.COMPILED, digest.hexdigest())
"""


def test_the_compiled_mems_kernel_gives_the_bits_of_the_python_one():
    """The MEMS sensors' outputs over a manoeuvre, with fmus/kernels/mems.py compiled (when
    a C compiler and mypyc are here) and as Python: the same bytes."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    from fmus.fmi.build import compile_kernel, compiler_stamp

    root = Path(__file__).resolve().parents[1]
    if compiler_stamp() is None or os.environ.get("QUADTRACK_KERNELS") == "pure":
        pytest.skip("no C compiler or no mypyc here: the kernels run as Python")
    assert compile_kernel("mems") is not None
    outs = []
    for pure in (False, True):
        env = dict(os.environ, PYTHONPATH=str(root))
        env.pop("QUADTRACK_KERNELS", None)
        if pure:
            env["QUADTRACK_KERNELS"] = "pure"
        done = subprocess.run([sys.executable, "-c", _MEMS_RUN, str(root)], cwd=root, env=env,
                              capture_output=True, text=True, timeout=300)  # fmt: skip
        assert done.returncode == 0, done.stderr[-2000:]
        outs.append(done.stdout.split())
    assert outs[0][0] == "True" and outs[1][0] == "False"
    assert outs[0][1] == outs[1][1]
