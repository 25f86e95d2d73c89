"""A quadrotor and a controller in one process (pure models, 1 ms steps): the closed-loop
bench of the controller tests. The controller sees the plant's sensors; the errors are the
target point minus the GPS position (eq 12-15 convention). With ``ahrs`` (the parameters of
an AttitudeEstimator, ``{}`` for its defaults) the controller's attitude and rates come from
the estimator, fed by the plant's MEMS gyroscope, accelerometer, magnetometer and GPS
velocity, instead of the plant's ideal AHRS (``imu_*``). The airframe is the idealized one
of the paper's model (:data:`IDEAL_AIRFRAME`: ideal motors, the OS4's drag, for the plant
and the controller's nominal model) unless ``plant`` and ``controller`` say otherwise: the
controller tests' numbers (docs/control.md) are of it; ``REALISTIC`` flies the Quadrotor's
defaults (30 ms motor lag, 0.2 N.s/m of rotor drag)."""

import numpy as np

from fmus.attitude_estimator import AttitudeEstimatorModel
from fmus.quadrotor import QuadrotorModel

#: the paper's model airframe (configs/paper_scenario.yaml): ideal motors, the OS4's drag
DRAG_OS4 = {"kftx": 5.567e-4, "kfty": 5.567e-4, "kftz": 6.354e-4}
IDEAL_AIRFRAME = {"motor_tau": 0.0, **DRAG_OS4}
#: the Quadrotor's and the controllers' defaults
REALISTIC = {"motor_tau": 0.03, "kftx": 0.2, "kfty": 0.2, "kftz": 0.2}


def feed(c, p, target, psi_d=0.0, ahrs=None):
    """Controller inputs from the plant's sensors; errors = target minus GPS position."""
    c.ex, c.ey, c.ez = target[0] - p.gps_x, target[1] - p.gps_y, target[2] - p.gps_z
    c.dex, c.dey, c.dez = -p.gps_vx, -p.gps_vy, -p.gps_vz
    c.psi_d = psi_d
    if ahrs is None:
        c.phi, c.theta, c.psi = p.imu_phi, p.imu_theta, p.imu_psi
        c.p, c.q, c.r = p.imu_p, p.imu_q, p.imu_r
    else:
        c.phi, c.theta, c.psi = ahrs.phi, ahrs.theta, ahrs.psi
        c.p, c.q, c.r = ahrs.p, ahrs.q, ahrs.r
    c.vx, c.vy, c.vz = p.gps_vx, p.gps_vy, p.gps_vz


def feed_ahrs(a, p):
    """The estimator's inputs from the plant's MEMS sensors and GPS velocity."""
    a.gyro_x, a.gyro_y, a.gyro_z = p.gyro_x, p.gyro_y, p.gyro_z
    a.acc_x, a.acc_y, a.acc_z = p.acc_x, p.acc_y, p.acc_z
    a.mag_x, a.mag_y, a.mag_z = p.mag_x, p.mag_y, p.mag_z
    a.gps_vx, a.gps_vy, a.gps_vz = p.gps_vx, p.gps_vy, p.gps_vz


def closed_loop(
    controller_class, seconds, target, plant=None, controller=None, psi_d=0.0, dt=1e-3,
    ahrs=None,
):  # fmt: skip
    """Run ``seconds``; rows ``t x y z psi U2 U3 U4`` after every step, and with ``ahrs``
    also the estimator's errors ``phi theta psi`` (estimate minus truth, rad)."""
    p = QuadrotorModel(**{**IDEAL_AIRFRAME, **(plant or {})})
    p.initialize()
    a = None
    if ahrs is not None:
        a = AttitudeEstimatorModel(**ahrs)
        feed_ahrs(a, p)
        a.initialize()
    drag = {k: v for k, v in {**IDEAL_AIRFRAME, **(plant or {})}.items() if k in DRAG_OS4}
    c = controller_class(**{**drag, **(controller or {})})  # the nominal drag: the plant's
    feed(c, p, target, psi_d, a)
    c.initialize()
    rows = []
    for k in range(int(round(seconds / dt))):
        t = k * dt
        feed(c, p, target, psi_d, a)
        c.step(t, dt)
        p.w1, p.w2, p.w3, p.w4 = c.w1, c.w2, c.w3, c.w4
        p.step(t, dt)
        row = (t + dt, p.x, p.y, p.z, p.psi, c.U2, c.U3, c.U4)
        if a is not None:
            feed_ahrs(a, p)
            a.step(t, dt)
            row += (a.phi - p.phi, a.theta - p.theta, a.psi - p.psi)
        rows.append(row)
    return np.array(rows)
