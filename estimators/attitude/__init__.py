"""Attitude estimation from MEMS inertial sensors, a magnetometer and the GPS velocity, and
the height above the ground from the rangefinder and the barometer (plain floats: it runs at
1 kHz; no FMI).

``estimators.attitude.altimeter``
    the rangefinder levelled with the estimated attitude, the barometer beyond its range.
``estimators.attitude.complementary``
    the nonlinear complementary filter on SO(3) with gyro-bias integral, velocity-aided while
    the GPS is good, and its parameter table (the AttitudeEstimator FMU wraps it).
``estimators.attitude.gps``
    the monitor that decides whether a GPS velocity sample may aid the attitude.
``estimators.attitude.quaternion``
    unit quaternions of the body-to-inertial rotation: Euler angles, rotation, integration.

Frames and the maths: docs/sensors.md, "The attitude estimator".
"""
