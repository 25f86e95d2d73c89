"""The attitude estimator in the loop of the plant and the SMC (tests/helpers/closed_loop.py):
the controller flies on the estimator's attitude and rates (MEMS gyroscope, accelerometer,
magnetometer at their BMI088-class defaults, GPS velocity with 2 cm/s of noise), not on the
truth. It holds hover and flies a 5 m step; the estimator's steady tilt error is what the
accelerometer's errors predict (a gravity- or velocity-referenced attitude cannot tell an
accelerometer bias b from a tilt b/g), and its gyro-bias estimate is the plant's gyro bias."""

import math

import numpy as np
import pytest

from fmus.attitude_estimator import AttitudeEstimatorModel
from fmus.controller import SlidingModeControllerModel
from fmus.quadrotor import QuadrotorModel
from tests.helpers.closed_loop import DRAG_OS4, IDEAL_AIRFRAME, closed_loop, feed, feed_ahrs

PLANT = {"z0": 5.0, "gps_pos_noise": 0.02, "gps_vel_noise": 0.02, "seed": 0, **IDEAL_AIRFRAME}
G = 9.81


def _run(seconds, target):
    return closed_loop(SlidingModeControllerModel, seconds, target, plant=PLANT, ahrs={})


def _predicted_tilt_error():
    """(roll, pitch) the estimator should settle at: the attitude that a level vehicle's
    accelerometer reading ``(I + M) g e3 + b0`` would mean."""
    plant = QuadrotorModel(**PLANT)
    plant.initialize()
    acc = plant._mems.acc
    reading = (np.eye(3) + np.reshape(acc.matrix, (3, 3))) @ [0.0, 0.0, G] + acc.turn_on_bias
    roll = math.atan2(reading[1], reading[2])
    pitch = math.atan2(-reading[0], math.hypot(reading[1], reading[2]))
    return np.array([roll, pitch]), plant._mems.gyro


def test_hover_on_the_estimator_is_stable_with_the_tilt_error_the_accelerometer_predicts():
    rows = _run(20.0, (0.0, 0.0, 5.0))
    late = rows[rows[:, 0] >= 15.0]
    position = np.linalg.norm(late[:, 1:4] - [0.0, 0.0, 5.0], axis=1)
    assert np.max(position) < 0.03  # no integral in the law: the tilt error's small offset
    predicted, _ = _predicted_tilt_error()
    assert np.degrees(np.abs(predicted)).max() > 0.1  # this seed's errors are not negligible
    assert np.mean(late[:, 8:10], axis=0) == pytest.approx(predicted, abs=math.radians(0.04))
    assert np.max(np.abs(np.degrees(late[:, 8:10]))) < 0.35  # roll, pitch error (deg)


def test_the_gyro_bias_estimate_is_the_plants_gyro_bias():
    plant = QuadrotorModel(**PLANT)
    plant.initialize()
    ahrs = AttitudeEstimatorModel()
    feed_ahrs(ahrs, plant)
    ahrs.initialize()
    controller = SlidingModeControllerModel(**DRAG_OS4)
    feed(controller, plant, (0.0, 0.0, 5.0), 0.0, ahrs)
    controller.initialize()
    h = 1e-3
    for k in range(30000):
        feed(controller, plant, (0.0, 0.0, 5.0), 0.0, ahrs)
        controller.step(k * h, h)
        plant.w1, plant.w2, plant.w3, plant.w4 = (controller.w1, controller.w2, controller.w3,
                                                  controller.w4)  # fmt: skip
        plant.step(k * h, h)
        feed_ahrs(ahrs, plant)
        ahrs.step(k * h, h)
    gyro = plant._mems.gyro
    true_bias = np.add(gyro.turn_on_bias, gyro.state[:3])  # turn-on plus bias instability
    estimate = (ahrs.bias_x, ahrs.bias_y, ahrs.bias_z)
    assert np.degrees(np.abs(true_bias)).max() > 0.05  # deg/s: a bias worth learning
    # within 0.01 deg/s after 30 s (the heading's bias loop, k_mag / 4, is the slowest)
    assert estimate == pytest.approx(true_bias, abs=math.radians(0.01))


def test_a_5m_step_on_the_estimator_converges_and_the_attitude_error_stays_small():
    rows = _run(20.0, (5.0, 0.0, 5.0))
    overshoot = np.max(rows[:, 1]) - 5.0
    assert overshoot < 0.5 and abs(rows[-1, 1] - 5.0) < 0.03
    assert np.max(np.abs(rows[:, 3] - 5.0)) < 0.3  # altitude kept
    errors = np.degrees(np.abs(rows[:, 8:10]))
    assert errors.max() < 1.0  # roll, pitch (deg) while accelerating at up to ~20 deg of tilt
