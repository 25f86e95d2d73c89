"""VisionEstimator: position and velocity errors from the camera's target features (section 5).

Inputs are the Camera FMU's pixel coordinates of the target's four vertices (paper order),
its ``visible`` flag and ``frame`` counter, and the measured attitude and yaw rate (the
Quadrotor's IMU outputs). Once per new ``frame`` it runs :class:`estimators.vision.pipeline.
VisionPipeline`:

    virtual reprojection with the measured roll and pitch        (eq 37)
    centroid, relative height by model matching (D = 2 s)         (eq 38, 49)
    horizontal errors rotated to the inertial frame by psi       (eq 39)
    r_trg, z_d = r_trg z_rel / (upsilon r_opt), ez = z_d - z_rel  (eq 40-43)
    optic flow (finite differences or Kalman), velocity errors    (eq 45-48)

Errors are desired minus actual in the inertial frame (ex, ey = target minus UAV). They refer
to the camera's optical centre (5 cm below the centre of mass; ``z_rel`` = camera height above
the target plane), unless ``com_reference`` is set: then ex, ey, z_rel, z_d refer to the
centre of mass, ``cam_offset`` above the camera along z_body (rates stay the camera's).

Timing (docs/vision.md, "Timing"): an image reaches the estimator ``latency`` seconds after
its exposure (the Camera's ``exposure_time``, input of the same name). The estimator keeps
the last ``attitude_buffer`` seconds of its attitude, yaw-rate and altimeter inputs
(fmus/parts/input_history.py) and uses those of the exposure time, not the present ones: eq
(37) levels the image with the attitude it was taken at. The optic flow's intervals are the
exposures'. ``estimate_time`` carries the exposure time with the estimate (the guidance treats
it as a delayed measurement). ``exposure_time < 0`` (unconnected): the image is of now.

Between frames the outputs hold. When the target is not visible, or the features are
degenerate (coincident, collinear, zero area, outside the image, NaN), ``valid`` is false and
the outputs hold their last valid values: never NaN, never an exception. The first valid frame
after a loss only initializes the optic flow (``valid`` stays false for that frame).
"""

from __future__ import annotations

from estimators.parameters import CameraIntrinsics
from estimators.vision.equations import VisionParameters
from estimators.vision.pipeline import VisionPipeline

from .model import (
    INPUT,
    OUTPUT,
    PARAMETER,
    Model,
    Var,
    inputs,
    outputs,
    parameter_vars,
    require,
    require_non_negative,
    require_positive,
    table_values,
)
from .parts.input_history import InputHistory

VARIABLES = (
    *inputs("pixel column of target vertex, along x_cam", "u1 u2 u3 u4", "px"),
    *inputs("pixel row of target vertex, along y_cam", "n1 n2 n3 n4", "px"),
    Var("visible", INPUT, False, "all four target vertices are in the image", type=bool),
    Var("frame", INPUT, 0, "camera frame counter: a new value is a new image", type=int),
    Var("exposure_time", INPUT, -1.0,
        "camera: when the image was exposed (< 0: not given, the image is of now)", "s"),
    Var("phi", INPUT, 0.0, "measured roll", "rad"),
    Var("theta", INPUT, 0.0, "measured pitch", "rad"),
    Var("psi", INPUT, 0.0, "measured yaw", "rad"),
    Var("psi_dot", INPUT, 0.0, "measured yaw rate (Euler rate)", "rad/s"),
    Var(
        "alt",
        INPUT,
        0.0,
        "altimeter: height of the centre of mass above the ground (used with depth_source 1)",
        "m",
    ),
    *parameter_vars(CameraIntrinsics),  # the Camera's intrinsics (eq 33), same table
    Var("attitude_buffer", PARAMETER, 0.25,
        "how long the attitude and altimeter inputs are kept (the longest image latency)", "s"),
    *parameter_vars(VisionParameters),
    *outputs("horizontal position error, target minus UAV, inertial (eq 39)", "ex ey", "m"),
    Var("ez", OUTPUT, 0.0, "vertical error z_d - z_rel", "m"),
    *outputs("horizontal velocity error, target minus UAV, inertial (eq 48)", "dex dey", "m/s"),
    Var("dez", OUTPUT, 0.0, "vertical error rate, -d(z_rel)/dt (eq 48)", "m/s"),
    Var("z_rel", OUTPUT, 0.0, "height above the target plane (eq 49)", "m"),
    Var("z_d", OUTPUT, 0.0, "desired height above the target (eq 43)", "m"),
    Var("r_trg", OUTPUT, 0.0, "target radius in the virtual image (eq 40)", "px"),
    Var("valid", OUTPUT, False, "outputs computed from the current frame", type=bool),
    Var(
        "estimate_frame",
        OUTPUT,
        -1,
        "camera frame of the last valid estimate (a new value: a new estimate)",
        type=int,
    ),
    Var("estimate_time", OUTPUT, 0.0, "exposure time of the image of the last valid estimate",
        "s"),
)

_HELD = ("ex", "ey", "ez", "dex", "dey", "dez", "z_rel", "z_d", "r_trg")


class VisionEstimatorModel(Model):
    """Vision estimator of section 5 (eq 37-49), updated once per camera frame."""

    description = "Target position/velocity errors from the image, virtual camera (eq 37-49)"
    VARIABLES = VARIABLES

    def initialize(self) -> None:
        require_positive(
            self,
            "f",
            "kx",
            "ky",
            "width",
            "height",
            "half_size",
            "r_opt",
            "kf_meas_noise",
            "kf_init_vel_std",
            "z_rel_min",
            "max_gap",
            "attitude_buffer",
        )
        require_non_negative(self, "u0", "n0", "kf_accel_noise", "min_area", "cam_offset")
        require(0.0 < self.upsilon <= 1.0, "upsilon", "0 < upsilon <= 1", self.upsilon)
        require(self.flow_method in (0, 1), "flow_method", "0 or 1", self.flow_method)
        require(self.depth_source in (0, 1), "depth_source", "0 or 1", self.depth_source)
        require(
            self.z_rel_max > self.z_rel_min,
            "z_rel_max",
            f"> z_rel_min ({self.z_rel_min})",
            self.z_rel_max,
        )
        self._pipeline = VisionPipeline(
            table_values(CameraIntrinsics, self), table_values(VisionParameters, self)
        )
        self._last_frame = None  # the first step processes whatever frame is present
        self._history = InputHistory(self.attitude_buffer)
        self.valid = False
        for name in _HELD:
            setattr(self, name, 0.0)

    def check_inputs_finite(self) -> None:
        """Accept NaN/inf inputs: a non-finite feature or attitude gives ``valid = False``
        (outputs held) instead of a failed step."""

    def step(self, t: float, dt: float) -> None:
        sample = (self.phi, self.theta, self.psi, self.psi_dot, self.alt)
        self._history.append(t, t + dt, sample)
        if self.frame == self._last_frame:
            return  # (hold) no new image
        self._last_frame = self.frame
        te = self.exposure_time
        if te >= 0.0:  # the inputs of the step in which the image was exposed
            t, sample = self._history.at(te)
        phi, theta, psi, psi_dot, alt = sample
        est = self._pipeline.process(
            t,
            (self.u1, self.u2, self.u3, self.u4),
            (self.n1, self.n2, self.n3, self.n4),
            self.visible,
            phi,
            theta,
            psi,
            psi_dot,
            self._pipeline.altimeter_depth(alt, phi, theta),
        )
        self.valid = est.valid
        if est.valid:
            self.estimate_frame = self.frame
            self.estimate_time = te if te >= 0.0 else t + dt
            for name in _HELD:
                setattr(self, name, getattr(est, name))
