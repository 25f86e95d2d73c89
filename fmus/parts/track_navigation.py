"""GPS-free navigation of the tracking phase (section 2.2: vision, the IMU and the altimeter).

The MissionGuidance's ``track_nav = 1`` (docs/guidance.md, "Tracking without GPS"). Three
filters of :mod:`estimators.tracking.target_motion`, each driven by the UAV's own acceleration from
the IMU: the accelerometer's specific force ``f`` (body frame) rotated by the IMU attitude,
gravity removed (z up, docs/conventions.md)::

    a_uav = R(phi, theta, psi) f - (0, 0, g)

* per horizontal axis, the target relative to the UAV, ``(e, e', a_t)``:
  ``e'' = a_t - a_uav``; measured by the VisionEstimator's ``e`` (and ``e'`` when
  ``kf_vel_noise > 0``; by default not: the optic flow's ``e'`` lags, and while the UAV
  accelerates the filter took the lag for a target acceleration, up to 1.9 m/s^2 in
  paper_wind.yaml's first second of tracking) on each new estimate; between frames, and
  during a short loss of the target, the filter predicts (the dead reckoning from the last
  visual estimate). The filter is one Kalman filter (``kf_target_model`` 0: the target's
  acceleration a random walk of PSD ``kf_jerk_psd``) or the manoeuvre-adaptive IMM of a quiet
  and a manoeuvre model (1: :mod:`estimators.tracking.imm`, the ``imm_*`` parameters). The
  standard deviation of ``e`` is ``kf_pos_noise``, or with ``kf_pos_noise_angle`` > 0
  ``sqrt(kf_pos_noise^2 + (kf_pos_noise_angle z)^2)`` at the altitude filter's height ``z``
  (pixel and attitude noise are angles: the error they make on the ground grows with the
  height, 1.15 mrad x z measured in paper.yaml from 20 m down to 4.4 m);
* the altitude and its rate ``(z, z')``: ``z'' = a_uav_z``, measured by the altimeter every
  step (it runs in every phase, so that it has converged when tracking starts); in track
  ``dez = -z'`` (a ground target: the relative vertical rate is the UAV's own);
* the UAV's horizontal position and velocity, integrated from ``a_uav`` from the last GPS fix
  before tracking (strapdown dead reckoning, which drifts: only for ``x_ref``, the drag
  term of the controller, ``kft v / m``, about 1e-3 m/s^2 at walking pace, and the hold of
  the LOST phase that follows a loss of the target, which reads no GPS either; no tracking
  error depends on it).

The estimated target acceleration ``a_t`` is the feedforward ``x_d''`` of eq (22) (the
controller's ``ddx_d``, ``ddy_d``), clipped in magnitude to ``a_ff_max``.

The visual estimate is of its image's exposure time (the VisionEstimator's
``estimate_time``, input ``vis_time``), which the camera's latency puts tens of
milliseconds in the past: it is a **delayed measurement**. The navigator keeps the inputs
``-a_uav`` of the last ``kf_max_delay`` seconds and updates the present state with the
measurement of the past one in exact closed form (:mod:`estimators.tracking.delayed`: the
same as an update of a copy stored at the exposure time predicted again to now); an estimate
older than that is dropped (``dropped``). ``vis_time < 0`` (unconnected) or within the
present step: the update of now, bit for bit the filters without latency.
"""

from __future__ import annotations

import math
from collections import deque

from estimators.tracking import delayed
from estimators.tracking.imm import ManoeuvreIMM
from estimators.tracking.target_motion import KinematicFilter

from ..model import PARAMETER, Var, require, require_non_negative, require_positive

#: the MissionGuidance's parameters of the GPS-free tracking (track_nav = 1)
PARAMETERS = (
    Var("track_nav", PARAMETER, 0,
        "tracking navigation: 0 the vision errors and GPS (as printed), 1 GPS-free: "
        "Kalman filters on vision, IMU and altimeter, target acceleration fed forward",
        type=int),
    Var("g", PARAMETER, 9.81, "gravitational acceleration (accelerometer to acceleration)",
        "m/s2"),
    Var("kf_target_model", PARAMETER, 0,
        "filter of the target relative to the UAV: 0 one Kalman filter (kf_jerk_psd), "
        "1 the manoeuvre-adaptive IMM of a quiet and a manoeuvre model (imm_*)", type=int),
    Var("kf_jerk_psd", PARAMETER, 0.05,
        "PSD of the target acceleration's random walk (white jerk)", "m2/s5"),
    Var("imm_jerk_psd_quiet", PARAMETER, 0.01,
        "IMM: PSD of the target acceleration's random walk, quiet model", "m2/s5"),
    Var("imm_jerk_psd_manoeuvre", PARAMETER, 100.0,
        "IMM: PSD of the target acceleration's random walk, manoeuvre model", "m2/s5"),
    Var("imm_time_quiet", PARAMETER, 0.3, "IMM: mean time in the quiet model", "s"),
    Var("imm_time_manoeuvre", PARAMETER, 2.0, "IMM: mean time in the manoeuvre model", "s"),
    Var("kf_acc_noise", PARAMETER, 0.05,
        "standard deviation of the UAV acceleration from the IMU, per step", "m/s2"),
    Var("kf_pos_noise", PARAMETER, 0.01, "standard deviation of the visual e", "m"),
    Var("kf_pos_noise_angle", PARAMETER, 0.0,
        "standard deviation of the visual e per metre of height (pixel and attitude noise), "
        "added to kf_pos_noise in quadrature (0: e's noise does not grow with the height)",
        "rad"),
    Var("kf_vel_noise", PARAMETER, 0.0,
        "standard deviation of the visual e' (0: e' not used as a measurement)", "m/s"),
    Var("kf_init_acc_std", PARAMETER, 0.3, "initial standard deviation of a_t", "m/s2"),
    Var("kf_alt_noise", PARAMETER, 0.02, "standard deviation of the altimeter", "m"),
    Var("kf_alt_psd", PARAMETER, 0.01,
        "PSD of the unmodelled vertical acceleration (altitude filter)", "m2/s3"),
    Var("kf_output_tau", PARAMETER, 0.0,
        "time constant of a first-order low-pass on the estimated e' and a_t that the "
        "controller gets (0: none; they jump at each frame)", "s"),
    Var("a_ff_max", PARAMETER, 2.0,
        "clip of the acceleration feedforward ddx_d, ddy_d (each of ddz_d)", "m/s2"),
    Var("kf_max_delay", PARAMETER, 0.25,
        "oldest visual estimate (exposure time before now) the filters take", "s"),
)  # fmt: skip
#: the parameters that must be >= 0 / > 0
NON_NEGATIVE = ("kf_jerk_psd", "kf_acc_noise", "kf_vel_noise", "kf_alt_psd", "a_ff_max",
                "imm_jerk_psd_quiet", "imm_jerk_psd_manoeuvre", "kf_pos_noise_angle",
                "kf_output_tau", "kf_max_delay")
POSITIVE = ("g", "kf_pos_noise", "kf_init_acc_std", "kf_alt_noise", "imm_time_quiet",
            "imm_time_manoeuvre")


def check(model) -> None:
    """The parameters above, whatever ``track_nav`` (a bad one fails initialization)."""
    require_non_negative(model, *NON_NEGATIVE)
    require_positive(model, *POSITIVE)
    require(model.kf_target_model in (0, 1), "kf_target_model", "0 or 1", model.kf_target_model)


def clip_norm(x: float, y: float, limit: float) -> tuple[float, float]:
    """``(x, y)`` scaled down, direction kept, to a magnitude of at most ``limit``."""
    h = math.hypot(x, y)
    if h > limit:
        return x * limit / h, y * limit / h
    return x, y


class TrackNavigator:
    """The filters of the module docstring; ``model`` gives the parameters above."""

    def __init__(self, model) -> None:
        self.p = model
        self.axes = [self._target_filter(model) for _ in "xy"]
        self.altitude = KinematicFilter(2, model.kf_alt_psd, model.kf_acc_noise)
        self.altitude.reset((model.alt, 0.0), (model.kf_alt_noise, 1.0))
        self.acc = (0.0, 0.0, 0.0)
        self.position = [0.0, 0.0]
        self.velocity = [0.0, 0.0]
        self.started = False  # the horizontal filters have a first estimate
        self._frame = None
        self._smooth = None
        self._log: deque = deque()  # (t_start, -a_uav_x, -a_uav_y) of the recent steps
        self.dropped = 0

    @staticmethod
    def _target_filter(model):
        """One axis's filter of the target relative to the UAV: ``kf_target_model``."""
        if model.kf_target_model == 1:
            return ManoeuvreIMM(
                (model.imm_jerk_psd_quiet, model.imm_jerk_psd_manoeuvre),
                model.kf_acc_noise,
                (model.imm_time_quiet, model.imm_time_manoeuvre),
            )
        return KinematicFilter(3, model.kf_jerk_psd, model.kf_acc_noise)

    def sense(self, phi, theta, psi, f_body, alt, h: float, t: float = 0.0) -> None:
        """Every step (from ``t`` to ``t + h``): the UAV's acceleration, the altitude filter,
        the log of the inputs (for the delayed visual estimates)."""
        # R f with R = Rz(psi) Ry(theta) Rx(phi), as estimators.geometry.rotation_zyx and apply
        # compute it (the same products in the same order), without their tuples: 1 kHz
        cf, sf = math.cos(phi), math.sin(phi)
        ct, st = math.cos(theta), math.sin(theta)
        cp, sp = math.cos(psi), math.sin(psi)
        f0, f1, f2 = f_body
        ax = cp * ct * f0 + (cp * st * sf - sp * cf) * f1 + (cp * st * cf + sp * sf) * f2
        ay = sp * ct * f0 + (sp * st * sf + cp * cf) * f1 + (sp * st * cf - cp * sf) * f2
        az = -st * f0 + ct * sf * f1 + ct * cf * f2
        self.acc = (ax, ay, az - self.p.g)
        log = self._log
        log.append((t, -ax, -ay))
        while log[0][0] < t - self.p.kf_max_delay:
            log.popleft()
        self.altitude.predict(self.acc[2], h)
        self.altitude.update(0, alt, self.p.kf_alt_noise**2)

    def start(self, gps_position, gps_velocity) -> None:
        """Entering track: dead reckoning from the last GPS fix; the target not yet seen."""
        self.position = list(gps_position[:2])
        self.velocity = list(gps_velocity[:2])
        self.started = False
        self._frame = None
        self._smooth = None  # the low-passed (e', a_t) per axis (kf_output_tau > 0)

    def dead_reckon(self, h: float) -> None:
        """One step of the strapdown dead reckoning of the UAV's horizontal position."""
        for i in range(2):
            self.velocity[i] += self.acc[i] * h
            self.position[i] += self.velocity[i] * h

    def hold(self, reference, h: float) -> tuple[float, float, float, float, float, float]:
        """LOST without GPS: the errors (reference minus estimate, and minus the estimated
        velocity: the reference is at rest) that hold the UAV at ``reference`` = (x, y, z),
        from the dead reckoning and the altitude filter; returns (ex, ey, ez, dex, dey, dez)."""
        self.dead_reckon(h)
        z_hat, vz_hat = self.altitude.x
        (x, y), (vx, vy) = self.position, self.velocity
        return (reference[0] - x, reference[1] - y, reference[2] - z_hat, -vx, -vy, -vz_hat)

    def fix(self) -> tuple[tuple, tuple]:
        """The navigation's own (position, velocity), to dead-reckon on from (no GPS fix)."""
        z_hat, vz_hat = self.altitude.x
        return (*self.position, z_hat), (*self.velocity, vz_hat)

    def track(self, h: float, frame: int, valid: bool, e, de, t: float = 0.0,
              te: float = -1.0) -> bool:
        """One step in track, from ``t`` to ``t + h``: predict, and on a new valid estimate
        (``frame`` changed) update with the visual ``e`` and ``e'`` (per axis) of its exposure
        time ``te`` (< 0: of now). Returns whether an estimate exists (a valid frame was seen
        since :meth:`start`)."""
        self.dead_reckon(h)
        new = valid and frame != self._frame
        if self.started:
            for i, axis in enumerate(self.axes):
                axis.predict(-self.acc[i], h)
        if not new:
            self._low_pass(h)
            return self.started
        self._frame = frame
        since = self._since(te)
        if since is None:  # older than the inputs kept: dropped
            self.dropped += 1
            self._low_pass(h)
            return self.started
        p = self.p
        sigma = self.position_noise()
        for i, axis in enumerate(self.axes):
            inputs = [entry[1 + i] for entry in since]
            if not self.started:
                axis.reset((e[i], de[i], 0.0), (sigma, 1.0, p.kf_init_acc_std))
                self._predict_through(axis, inputs, h)
                continue
            measurements = [(0, e[i], sigma**2)]
            if p.kf_vel_noise > 0.0:
                measurements.append((1, de[i], p.kf_vel_noise**2))
            if isinstance(axis, ManoeuvreIMM):
                delayed.imm_update(axis, measurements, h, inputs)
            else:
                for k, z, r in measurements:
                    delayed.kinematic_update(axis, k, z, r, h, inputs)
        self.started = True
        self._low_pass(h)
        return True

    def _since(self, te: float):
        """The logged steps that began at or after the exposure time ``te`` (the filters
        have predicted through them since the image was taken): none for ``te < 0`` or
        within the present step, None when ``te`` is older than the log."""
        log = self._log
        if te < 0.0 or log[-1][0] < te - 1e-9:
            return []
        if log[0][0] > te + 1e-9:
            return None
        return [entry for entry in log if entry[0] >= te - 1e-9]

    @staticmethod
    def _predict_through(axis, inputs, h: float) -> None:
        """A filter just reset at an exposure time, predicted to now through ``inputs``."""
        if isinstance(axis, ManoeuvreIMM):
            delayed.fast_forward(axis, len(inputs) * h, delayed.input_effect(inputs, h),
                                 delayed.input_noise(len(inputs), h, axis.sigma_u))
            return
        for u in inputs:
            axis.predict(u, h)

    def _low_pass(self, h: float) -> None:
        """With ``kf_output_tau`` > 0 the estimated ``e'`` and ``a_t`` through the first-order
        low-pass ``y <- y + (1 - exp(-h / tau)) (x - y)``, from their first estimate on: the
        estimate jumps at every frame, and fed to the controller as they are the jumps make the
        torques chatter."""
        tau = self.p.kf_output_tau
        if tau <= 0.0 or not self.started:
            return
        xs = [axis.x for axis in self.axes]
        if self._smooth is None:
            self._smooth = [[x[1], x[2]] for x in xs]
            return
        k = -math.expm1(-h / tau)
        for y, x in zip(self._smooth, xs):
            y[0] += k * (x[1] - y[0])
            y[1] += k * (x[2] - y[1])

    def position_noise(self) -> float:
        """The standard deviation of the visual ``e`` at the altitude filter's height ``z``:
        ``sqrt(kf_pos_noise^2 + (kf_pos_noise_angle z)^2)`` (a pixel or attitude error is an
        angle: its error on the ground grows with the height)."""
        p = self.p
        if p.kf_pos_noise_angle == 0.0:
            return p.kf_pos_noise
        return math.hypot(p.kf_pos_noise, p.kf_pos_noise_angle * self.altitude.x[0])

    def relative(self, i: int) -> tuple[float, float, float]:
        """The estimate ``(e, e', a_t)`` along axis ``i`` (0 x, 1 y); ``e'`` and ``a_t``
        low-passed with ``kf_output_tau`` > 0."""
        x = self.axes[i].x
        if self._smooth is not None:
            return x[0], self._smooth[i][0], self._smooth[i][1]
        return x[0], x[1], x[2]

    def feedforward(self) -> tuple[float, float]:
        """The target acceleration estimate, clipped to ``a_ff_max``: ``(ddx_d, ddy_d)``."""
        if self._smooth is not None:
            return clip_norm(self._smooth[0][1], self._smooth[1][1], self.p.a_ff_max)
        return clip_norm(self.axes[0].x[2], self.axes[1].x[2], self.p.a_ff_max)
