"""The per-frame vision estimator: eq (37)-(49) of :mod:`estimators.vision.equations` for one image,
plus the optic flow between frames (:mod:`estimators.vision.optic_flow`).

:func:`estimate_position` computes the position errors of one frame; :class:`VisionPipeline`
keeps what one frame needs of the previous one (the optic flow) and never raises for bad image
data (``valid = False`` with the reason): it is what the VisionEstimator FMU runs once per
camera frame. Frames and signs: :mod:`estimators.vision.equations`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..geometry import wrap_angle
from ..parameters import CameraIntrinsics
from .equations import (
    DEFAULT_PARAMETERS,
    VisionError,
    VisionParameters,
    camera_to_com,
    centroid,
    desired_height,
    horizontal_errors,
    polygon_area,
    relative_height,
    reproject_virtual,
    target_radius,
    velocity_errors,
)
from .optic_flow import FeatureFlowKalman, finite_difference_flow


@dataclass(frozen=True)
class PositionEstimate:
    """Per-frame position estimate (camera-referenced unless stated): virtual features
    ``vu, vn`` [px], ``ex, ey`` [m] (eq 39, inertial), ``z_rel`` [m] (eq 49, clamped),
    ``r_trg`` [px] (eq 40), ``z_d`` [m] (eq 43), ``ez = z_d - z_rel`` [m]; ``depth`` [m] is
    the virtual camera's distance to the target plane used in eq (39) and the image Jacobian:
    ``z_rel`` (eq 49), or the altimeter's when one is given (Remark 1)."""

    vu: np.ndarray
    vn: np.ndarray
    ex: float
    ey: float
    ez: float
    z_rel: float
    z_d: float
    r_trg: float
    depth: float = 0.0


def estimate_position(
    u,
    n,
    phi: float,
    theta: float,
    psi: float,
    cam: CameraIntrinsics,
    params: VisionParameters = DEFAULT_PARAMETERS,
    depth: float | None = None,
) -> PositionEstimate:
    """Eq (37)-(43), (49) for one frame of the square target's four vertices (paper order).

    ``depth``: the camera's height above the target plane from another sensor (the
    altimeter, Remark 1: "vz is assumed to be equal to the camera's vertical position"). It
    replaces the eq (49) height in eq (39); eq (49) still gives ``z_rel``, ``ez`` and ``z_d``.
    At 20 m the target's side is about 10 px, so 0.5 px of noise makes eq (49) uncertain by
    ~5 %, which scales eq (39) by as much; the altimeter is good to centimetres.

    Checks (each failure raises :class:`VisionError`): finite pixels and attitude, pixels
    inside the image ``[0, width] x [0, height]``, ``|phi|, |theta| < pi/2``, rays below the
    virtual image plane, virtual polygon area >= ``params.min_area`` px^2 (coincident or
    collinear points). ``z_rel`` is clamped to ``[params.z_rel_min, params.z_rel_max]``; the
    target half side and eq (41)'s ``r_opt`` and ``upsilon`` are those of ``params`` too.
    """
    u = np.asarray(u, dtype=float)
    n = np.asarray(n, dtype=float)
    if not (np.all(np.isfinite(u)) and np.all(np.isfinite(n))):
        raise VisionError("non-finite pixel coordinates")
    if not all(math.isfinite(a) for a in (phi, theta, psi)):
        raise VisionError("non-finite attitude")
    if abs(phi) >= 0.5 * math.pi or abs(theta) >= 0.5 * math.pi:
        raise VisionError("roll or pitch beyond 90 deg")
    if np.any(u < 0) or np.any(u > cam.width) or np.any(n < 0) or np.any(n > cam.height):
        raise VisionError("a feature lies outside the image")
    vu, vn = reproject_virtual(u, n, phi, theta, cam)  # (eq 37)
    if not polygon_area(vu, vn) >= params.min_area:
        raise VisionError("degenerate features (coincident or collinear, zero area)")
    vug, vng = centroid(vu, vn)  # (eq 38)
    z_rel = relative_height(vu, vn, 2.0 * params.half_size, cam)  # (eq 49) D = 2 s
    z_rel = min(max(z_rel, params.z_rel_min), params.z_rel_max)
    if depth is None:
        depth = z_rel
    elif not (math.isfinite(depth) and depth > 0.0):
        raise VisionError(f"altimeter depth {depth} m: expected a finite height > 0")
    ex, ey = horizontal_errors(vug, vng, depth, psi, cam)  # (eq 39)
    r_trg = target_radius(vu, vn, vug, vng)  # (eq 40)
    z_d = desired_height(r_trg, z_rel, params.r_opt, params.upsilon)  # (eq 41-43)
    return PositionEstimate(vu, vn, ex, ey, z_d - z_rel, z_rel, z_d, r_trg, depth)


@dataclass(frozen=True)
class FrameEstimate:
    """Result of :meth:`VisionPipeline.process`: ``valid`` is true when every field was
    computed from this frame (position and rates); ``reason`` says why not."""

    valid: bool
    reason: str
    ex: float = 0.0
    ey: float = 0.0
    ez: float = 0.0
    dex: float = 0.0
    dey: float = 0.0
    dez: float = 0.0
    z_rel: float = 0.0
    z_d: float = 0.0
    r_trg: float = 0.0


class VisionPipeline:
    """Per-frame estimator: eq (37)-(49) plus the optic flow, with the frame-to-frame state.

    ``cam`` is the camera's intrinsics, ``params`` the :class:`VisionParameters` (the names
    below are its fields). ``process(t, u, n, visible, phi, theta, psi, psi_dot)`` is called
    once per camera frame.
    The rates need two consecutive valid frames no more than ``max_gap`` seconds apart: the
    first valid frame after a loss (or the very first) only initializes the flow and returns
    ``valid = False``.

    ``flow_method`` 0, finite differences: rates at the midpoint of the two frames, the
    Jacobian at the midpoint features, ``z_rel`` and ``psi`` averaged (second-order exact).
    1, Kalman (:class:`~estimators.vision.optic_flow.FeatureFlowKalman`): filtered features and
    rates at the current frame.

    ``com_reference``: refer the position errors to the centre of mass instead of the
    camera (``cam_offset`` below it; :func:`camera_to_com`). Rates stay those of the camera.
    """

    def __init__(self, cam: CameraIntrinsics, params: VisionParameters = DEFAULT_PARAMETERS):
        if params.flow_method not in (0, 1):
            raise ValueError(f"flow_method = {params.flow_method}: expected 0 or 1")
        self.cam = cam
        self.params = params
        # the Kalman filter exists only for flow_method 1 (filterpy is slow to import)
        self.kalman = (
            FeatureFlowKalman(
                8, params.kf_meas_noise, params.kf_accel_noise, params.kf_init_vel_std
            )
            if params.flow_method == 1
            else None
        )
        self._prev = None  # (t, vu, vn, z_rel, psi) of the last valid frame

    def altimeter_depth(self, alt: float, phi: float, theta: float) -> float | None:
        """The camera's height above the ground from the altimeter's height of the centre of
        mass (Remark 1) when ``depth_source`` is 1, else None (eq 49 throughout)."""
        if self.params.depth_source == 0:
            return None
        # the camera sits cam_offset below the centre of mass along -z_body
        return alt - self.params.cam_offset * math.cos(phi) * math.cos(theta)

    def reset(self) -> None:
        """Forget the previous frame (the next valid frame re-initializes the flow)."""
        self._prev = None
        if self.kalman is not None:
            self.kalman.initialized = False

    def process(self, t, u, n, visible, phi, theta, psi, psi_dot, depth=None) -> FrameEstimate:
        """Estimate from one frame; never raises for bad image data (``valid = False``).

        ``depth``: the camera's height above the target plane from the altimeter, or None to
        use eq (49) throughout (see :func:`estimate_position`)."""
        if not visible:
            self.reset()
            return FrameEstimate(False, "target not visible")
        try:
            if not math.isfinite(psi_dot):
                raise VisionError("non-finite yaw rate")
            pos = estimate_position(u, n, phi, theta, psi, self.cam, self.params, depth)
            rates = self._rates(t, pos, psi, psi_dot)
        except (VisionError, ValueError, np.linalg.LinAlgError) as error:
            self.reset()
            return FrameEstimate(False, str(error))
        if rates is None:
            return FrameEstimate(False, "first frame: no optic flow yet")
        ex, ey, z_rel, z_d = pos.ex, pos.ey, pos.z_rel, pos.z_d
        if self.params.com_reference:
            offset = self.params.cam_offset
            ex, ey, z_rel, z_d = camera_to_com(ex, ey, z_rel, z_d, phi, theta, psi, offset)
        values = (ex, ey, z_d - z_rel, *rates, z_rel, z_d, pos.r_trg)
        if not all(math.isfinite(v) for v in values):
            self.reset()
            return FrameEstimate(False, "non-finite estimate")
        return FrameEstimate(True, "", *values)

    def _rates(self, t, pos: PositionEstimate, psi, psi_dot):
        prev = self._prev
        p = np.empty(8)
        p[0::2] = pos.vu
        p[1::2] = pos.vn
        self._prev = (t, p, pos.depth, psi)
        if prev is None or not (0.0 < t - prev[0] <= self.params.max_gap):
            if self.kalman is not None:
                self.kalman.reset(p)
            return None
        dt = t - prev[0]
        if self.params.flow_method == 0:
            p_mid, p_dot = finite_difference_flow(prev[1], p, dt)
            z = 0.5 * (prev[2] + pos.depth)
            psi_mid = prev[3] + 0.5 * wrap_angle(psi - prev[3])
        else:
            p_mid, p_dot = self.kalman.update(p, dt)
            z, psi_mid = pos.depth, psi
        return velocity_errors(
            p_mid[0::2], p_mid[1::2], p_dot[0::2], p_dot[1::2], z, psi_mid, psi_dot, self.cam
        )
