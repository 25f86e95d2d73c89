"""Vision estimation algorithms of section 5 (pure numpy/Python, no FMI).

``estimators.vision.equations``
    virtual-camera reprojection (eq 37), centroid (eq 38), relative height by model matching
    (eq 49), horizontal position errors (eq 39), target radius and desired altitude
    (eq 40-43), image Jacobian and velocity errors (eq 45-48), and the parameter table.
``estimators.vision.pipeline``
    one frame's estimate (:func:`~estimators.vision.pipeline.estimate_position`) and the per-frame
    pipeline :class:`~estimators.vision.pipeline.VisionPipeline` that the VisionEstimator FMU wraps.
``estimators.vision.optic_flow``
    optic flow of the virtual features from consecutive frames: finite differences or a
    constant-velocity Kalman filter (filterpy).
``estimators.attitude``
    the attitude and gyro bias from MEMS gyroscope, accelerometer, magnetometer and GPS
    velocity: a complementary filter on SO(3) (the AttitudeEstimator FMU; docs/sensors.md).

Frames and conventions: docs/vision.md. The package imports no FMI code: from ``fmus`` it
takes only the two leaf modules ``estimators.geometry`` (rotation, eq 8, angle wrapping) and
``estimators.parameters`` (parameter tables, the camera intrinsics), which import nothing but the
standard library.
"""
