"""Mission guidance: the flight strategy of Fig. 1 (section 2.2) as a state machine.

``phase`` (Integer output; the numbers and names are :data:`PHASE_NAMES`, the one table of
them, which other code imports):

* 0 CROSS: climb vertically to the cruise altitude ``z_cross`` (5 m), then fly to the search
  start point (``x_search``, ``y_search``) = (8, 7).
* 1 SEARCH: climb to ``z_search`` (20 m) above the search centre, fly out to the circle of
  radius R (the level coverage radius latched when the climb ends, fmus/parts/coverage.py)
  and follow it counter-clockwise.
* 2 TRACK: vision-based tracking with the VisionEstimator's errors.
* 3 LOST: the target was lost in TRACK: hold position and altitude (with ``track_nav`` 1 on
  the navigation, without GPS); back to TRACK if it is seen again, else after
  ``lost_hold_time`` back to SEARCH (climb and circle) centred at the last estimated target
  position.

In CROSS and SEARCH the reference (x_ref, y_ref, z_ref) moves at bounded speed and
acceleration (``v_cross``, ``v_search``, ``v_climb``, ``a_max``); the errors are reference minus
GPS position and reference velocity minus GPS velocity (desired minus actual, eq 12-15), so the
controller tracks the moving reference smoothly.

Transitions into TRACK (``track_mode``): 0 on detection only, 1 at ``t >= track_start_time``
only (fires once), 2 whichever comes first. Detection is the Camera's ``visible`` (and
``in_cca`` when ``detect_require_cca``) held without a break for ``confirm_time``; it is looked
for in CROSS and SEARCH (and LOST).

In TRACK the errors are the VisionEstimator's while ``vis_valid``:

* horizontal (ex, ey) clipped in magnitude to ``e_h_max`` (2 m), direction kept, so that the
  approach speed stays bounded (the SMC's sliding surface gives a speed of lambda e); on
  entering TRACK the clip grows from 0 at ``e_h_ramp`` (soft start: the first tilt towards a
  target near the image edge would otherwise swing the camera away from it);
* vertical ez clipped to +/- ``e_z_max`` (1.5 m), and no descent (ez <= 0 replaced by 0) while
  the horizontal error exceeds ``centre_fraction`` (1/4) of the half-footprint (from the
  estimated attitude and height, or the Camera's ``r_cca``: fmus/parts/coverage.py):
  descending with the target off centre shrinks the footprint and loses it;
* the rates dex, dey are the estimator's; dez is the estimator's (``track_dez_source`` 0) or
  ``-vz`` (1: a ground target; far less noisy than the optic flow of a 40 px target).

When ``vis_valid`` drops in TRACK the target is dead-reckoned from its last estimate (position
+ velocity, altitude held); after ``lost_time`` without a valid estimate the phase is LOST.
"""

from __future__ import annotations

import math

from .model import (
    INPUT,
    OUTPUT,
    PARAMETER,
    Model,
    Var,
    inputs,
    outputs,
    require,
    require_non_negative,
    require_positive,
)
from .parts import coverage
from .parts import track_navigation as nav
from .parts.reference import toward, toward_2d

#: The mission phases (the ``phase`` output) and their names: the one table of them, which
#: the ``phase`` variable's description and the orchestrator's figures read.
CROSS, SEARCH, TRACK, LOST = 0, 1, 2, 3
PHASE_NAMES: dict[int, str] = {CROSS: "cross", SEARCH: "search", TRACK: "track", LOST: "lost"}
_PHASES = ", ".join(f"{phase} {name}" for phase, name in PHASE_NAMES.items())
# sub-stages of CROSS and SEARCH
_CLIMB, _FLY, _OUT, _CIRCLE = 0, 1, 2, 3

VARIABLES = (
    *inputs("GPS position", "x y z", "m"),
    *inputs("GPS velocity", "vx vy vz", "m/s"),
    Var("visible", INPUT, False, "Camera: all four target vertices in the image", type=bool),
    Var("in_cca", INPUT, False, "Camera: target inside the camera coverage area", type=bool),
    Var("r_cca", INPUT, 0.0, "Camera: radius of the camera coverage area", "m"),
    Var("r_cca_level", INPUT, 0.0,
        "Camera: radius of the coverage area with the UAV level (sizes the search circle)", "m"),
    *inputs("VisionEstimator horizontal error, target minus UAV", "vis_ex vis_ey", "m"),
    Var("vis_ez", INPUT, 0.0, "VisionEstimator vertical error z_d - z_rel", "m"),
    *inputs("VisionEstimator error rates", "vis_dex vis_dey vis_dez", "m/s"),
    Var("vis_valid", INPUT, False, "VisionEstimator: estimate valid", type=bool),
    Var("vis_frame", INPUT, 0, "VisionEstimator: camera frame of its estimate (track_nav 1)",
        type=int),
    Var("vis_time", INPUT, -1.0,
        "VisionEstimator: exposure time of its estimate (track_nav 1; < 0: of now)", "s"),
    *inputs("IMU attitude (track_nav 1)", "phi theta psi", "rad"),
    *inputs("accelerometer, specific force, body frame (track_nav 1)", "acc_x acc_y acc_z",
            "m/s2"),
    Var("alt", INPUT, 0.0, "altimeter (track_nav 1)", "m"),
    Var("z_cross", PARAMETER, 5.0, "cruise altitude of the cross phase", "m"),
    Var("x_search", PARAMETER, 8.0, "search start point / circle centre x", "m"),
    Var("y_search", PARAMETER, 7.0, "search start point / circle centre y", "m"),
    Var("z_search", PARAMETER, 20.0, "search altitude", "m"),
    Var("r_search", PARAMETER, 9.6, "search circle radius when no footprint is known", "m"),
    Var("v_cross", PARAMETER, 2.0, "horizontal reference speed of the cross phase", "m/s"),
    Var("v_search", PARAMETER, 2.0, "horizontal reference speed of the search phase", "m/s"),
    Var("v_climb", PARAMETER, 1.5, "vertical reference speed", "m/s"),
    Var("a_max", PARAMETER, 1.0, "reference acceleration limit", "m/s2"),
    Var("arrive_tol", PARAMETER, 0.5, "distance at which a waypoint counts as reached", "m"),
    Var("psi_d_ref", PARAMETER, 0.0, "desired yaw (held in every phase)", "rad", tunable=True),
    Var("track_mode", PARAMETER, 2,
        "0: track on detection, 1: at track_start_time, 2: whichever first", type=int),
    Var("track_start_time", PARAMETER, 55.0, "forced start of tracking (track_mode 1, 2)", "s"),
    Var("confirm_time", PARAMETER, 0.2, "detection must hold this long", "s"),
    Var("detect_require_cca", PARAMETER, True, "detection also needs in_cca", type=bool),
    Var("e_h_max", PARAMETER, 2.0, "clip of the horizontal error magnitude", "m"),
    Var("e_z_max", PARAMETER, 1.5, "clip of the vertical error", "m"),
    Var("e_h_ramp", PARAMETER, 1.0,
        "growth rate of the horizontal clip from 0 on entering track; 0 = no ramp", "m/s"),
    Var("centre_fraction", PARAMETER, 0.25,
        "no descent while |e_h| > this fraction of the half-footprint"),
    Var("lost_time", PARAMETER, 0.5, "no valid estimate this long in track: lost", "s"),
    Var("lost_hold_time", PARAMETER, 3.0, "hold this long when lost, then search again", "s"),
    Var("track_dez_source", PARAMETER, 0,
        "vertical error rate in track: 0 the estimator's, 1 -vz (ground target)", type=int),
    *nav.PARAMETERS,
    *coverage.PARAMETERS,
    *outputs("error desired minus actual, inertial frame", "ex ey ez", "m"),
    *outputs("rate of the error, inertial frame", "dex dey dez", "m/s"),
    Var("psi_d", OUTPUT, 0.0, "desired yaw", "rad"),
    Var("phase", OUTPUT, CROSS, _PHASES, type=int),
    *outputs("reference position (target estimate in track)", "x_ref y_ref z_ref", "m"),
    *outputs("desired acceleration x_d'' (eq 22): the reference's, in track the target's "
             "estimate (track_nav 1)", "ddx_d ddy_d ddz_d", "m/s2"),
    *outputs("navigation velocity: GPS, in track (track_nav 1) without it",
             "nav_vx nav_vy nav_vz", "m/s"),
)  # fmt: skip


class MissionGuidanceModel(Model):
    """State machine of Fig. 1: cross, search, track (and lost); errors for the SMC."""

    description = "Mission guidance of Fig. 1 (ICINCO 2022): cross, search, track, lost"
    VARIABLES = VARIABLES

    def initialize(self) -> None:
        require_positive(
            self, "z_cross", "z_search", "r_search", "v_cross", "v_search", "v_climb", "a_max"
        )
        require_positive(self, "arrive_tol", "e_h_max", "e_z_max")
        require_non_negative(self, "confirm_time", "lost_time", "lost_hold_time", "e_h_ramp")
        require(0 < self.centre_fraction <= 1, "centre_fraction", "in (0, 1]", self.centre_fraction)
        require(self.track_mode in (0, 1, 2), "track_mode", "0, 1 or 2", self.track_mode)
        require(
            self.track_dez_source in (0, 1), "track_dez_source", "0 or 1", self.track_dez_source
        )
        for name in ("x_search", "y_search", "track_start_time", "psi_d_ref"):
            value = getattr(self, name)
            require(math.isfinite(value), name, "a finite number", value)
        self._started = False
        self.phase = CROSS
        self._stage = _CLIMB
        self._ref = [self.x, self.y, self.z]
        self._vref = [0.0, 0.0, 0.0]
        self._centre = (self.x_search, self.y_search)
        self._radius = self.r_search
        self._angle = 0.0
        self._omega_speed = 0.0
        self._detect_since = None
        self._forced_done = False
        self._invalid_since = None
        self._lost_since = 0.0
        self._target = None  # last valid target estimate (x, y, vx, vy)
        self._track_since = 0.0
        require(self.track_nav in (0, 1), "track_nav", "0 or 1", self.track_nav)
        nav.check(self)
        self._nav = nav.TrackNavigator(self) if self.track_nav == 1 else None
        self._coverage = coverage.Coverage(self)
        self._write_reference()
        self._write_feedforward((0.0, 0.0, 0.0), 1.0)

    # -- helpers --------------------------------------------------------------------------

    def _write_reference(self, e_h_max: float | None = None) -> None:
        """Errors from the reference: reference minus GPS, clipped (eq 12-15 convention)."""
        rx, ry, rz = self._ref
        self._set_errors(
            rx - self.x, ry - self.y, rz - self.z,
            self._vref[0] - self.vx, self._vref[1] - self.vy, self._vref[2] - self.vz,
            e_h_max,
        )  # fmt: skip
        self.x_ref, self.y_ref, self.z_ref = rx, ry, rz

    def _set_errors(self, ex, ey, ez, dex, dey, dez, e_h_max=None) -> None:
        e_h_max = self.e_h_max if e_h_max is None else e_h_max
        h = math.hypot(ex, ey)
        if h > e_h_max:
            ex *= e_h_max / h
            ey *= e_h_max / h
        self.ex, self.ey = ex, ey
        self.ez = min(max(ez, -self.e_z_max), self.e_z_max)
        self.dex, self.dey, self.dez = dex, dey, dez
        self.psi_d = self.psi_d_ref

    def _detected(self, now: float) -> bool:
        seen = self.visible and (self.in_cca or not self.detect_require_cca)
        if not seen:
            self._detect_since = None
            return False
        if self._detect_since is None:
            self._detect_since = now
        return now - self._detect_since >= self.confirm_time - 1e-12

    def _enter_track(self, now: float) -> None:
        self.phase = TRACK
        if self._nav is not None:  # dead reckoning from the last GPS fix (read before track)
            self._nav.start(*self._fix)
        self._invalid_since = None
        self._track_since = now

    def _enter_search(self, centre) -> None:
        """SEARCH from the current position: climb, fly out to the circle, circle."""
        self.phase = SEARCH
        self._centre = centre
        self._stage = _CLIMB
        self._ref = [self.x, self.y, self.z]
        self._vref = [0.0, 0.0, 0.0]
        self._detect_since = None

    # -- step ---------------------------------------------------------------------------

    def step(self, t: float, dt: float) -> None:
        now = t + dt
        if self._nav is not None:  # the UAV's acceleration and the altitude filter
            f_body = (self.acc_x, self.acc_y, self.acc_z)
            self._nav.sense(self.phi, self.theta, self.psi, f_body, self.alt, dt, t)
        v_before = tuple(self._vref)
        if not self._started:
            self._started = True
            self._ref = [self.x, self.y, self.z]
        detected = self._detected(now)
        forced = (
            self.track_mode in (1, 2) and not self._forced_done and now >= self.track_start_time
        )
        if self.phase in (CROSS, SEARCH):
            if forced or (detected and self.track_mode in (0, 2)):
                self._forced_done = self._forced_done or forced
                self._enter_track(now)
            else:
                self._advance_reference(dt)
        elif self.phase == LOST:
            if self.vis_valid and (self.visible or detected):
                self._enter_track(now)
            elif now - self._lost_since >= self.lost_hold_time - 1e-12:
                centre = self._target[:2] if self._target else (self.x, self.y)
                self._enter_search(tuple(centre))
                self._advance_reference(dt)
            else:
                self._vref = [0.0, 0.0, 0.0]
                self._hold(dt)
        if forced:
            self._forced_done = True
        if self.phase != TRACK:
            self._write_feedforward(v_before, dt)
        elif self._nav is not None:
            self._track_gps_free(t, dt)
        else:
            self._track(now)
            self.ddx_d = self.ddy_d = self.ddz_d = 0.0
            self.nav_vx, self.nav_vy, self.nav_vz = self.vx, self.vy, self.vz

    def _write_feedforward(self, v_before, dt: float) -> None:
        """Out of track: the reference's acceleration (its velocity's change over the step,
        clipped to a_ff_max: a stop at a waypoint is a one-step change), the GPS velocity,
        and the GPS fix that track's dead reckoning starts from."""
        a = [(v - v0) / dt for v, v0 in zip(self._vref, v_before)]
        self.ddx_d, self.ddy_d = nav.clip_norm(a[0], a[1], self.a_ff_max)
        self.ddz_d = min(max(a[2], -self.a_ff_max), self.a_ff_max)
        if self.phase == LOST and self._nav is not None:  # no GPS until the search again
            self._fix = self._nav.fix()
            self.nav_vx, self.nav_vy, self.nav_vz = self._fix[1]
            return
        self.nav_vx, self.nav_vy, self.nav_vz = self.vx, self.vy, self.vz
        self._fix = ((self.x, self.y, self.z), (self.vx, self.vy, self.vz))

    def _enter_lost(self, now: float, position: list) -> None:
        """LOST from TRACK: hold ``position`` (x, y, z), from this step on."""
        self.phase = LOST
        self._lost_since = now
        self._ref = position
        self._vref = [0.0, 0.0, 0.0]
        self._hold(0.0)

    def _centred_descent(self, ex: float, ey: float, ez: float, height: float) -> float:
        """``ez``, but no descent (``ez <= 0`` -> 0) while the target is off centre: further
        than ``centre_fraction`` of the half-footprint (fmus/parts/coverage.py, at ``height``)
        from the image centre (descending would shrink the footprint)."""
        half_footprint = self._coverage.half_footprint(height, self.vis_frame)
        if math.hypot(ex, ey) > self.centre_fraction * half_footprint:
            return max(ez, 0.0)
        return ez

    def _hold(self, dt: float) -> None:
        """LOST: hold the reference, on GPS, or with ``track_nav = 1`` on the navigation."""
        if self._nav is None:
            return self._write_reference()
        self._set_errors(*self._nav.hold(self._ref, dt))
        self.x_ref, self.y_ref, self.z_ref = self._ref

    def _advance_reference(self, dt: float) -> None:
        r, v = self._ref, self._vref
        a = self.a_max
        if self.phase == CROSS:
            if self._stage == _CLIMB:
                r[2], v[2] = toward(r[2], v[2], self.z_cross, self.v_climb, a, dt)
                if r[2] == self.z_cross:
                    self._stage = _FLY
            else:
                r[0], r[1], v[0], v[1] = toward_2d(
                    r[0], r[1], v[0], v[1], self.x_search, self.y_search, self.v_cross, a, dt
                )
                r[2], v[2] = toward(r[2], v[2], self.z_cross, self.v_climb, a, dt)
                near = math.hypot(self.x - self.x_search, self.y - self.y_search)
                if v[0] == v[1] == 0.0 and near < self.arrive_tol:
                    self._enter_search((self.x_search, self.y_search))
                    r, v = self._ref, self._vref
                    r[0], r[1] = self.x_search, self.y_search
                    r[2] = self.z_cross
        elif self._stage == _CLIMB:
            r[0], r[1], v[0], v[1] = toward_2d(
                r[0], r[1], v[0], v[1], *self._centre, self.v_search, a, dt
            )
            r[2], v[2] = toward(r[2], v[2], self.z_search, self.v_climb, a, dt)
            if r[2] == self.z_search and abs(self.z - self.z_search) < self.arrive_tol:
                self._radius = self._coverage.search_radius()  # the level coverage
                self._stage = _OUT
        elif self._stage == _OUT:
            gx, gy = self._centre[0] + self._radius, self._centre[1]
            r[0], r[1], v[0], v[1] = toward_2d(r[0], r[1], v[0], v[1], gx, gy, self.v_search, a, dt)
            if v[0] == v[1] == 0.0:
                self._stage = _CIRCLE
                self._angle = 0.0
                self._omega_speed = 0.0
        else:  # circle, counter-clockwise, speed ramped up at a_max
            self._omega_speed = min(self.v_search, self._omega_speed + a * dt)
            w = self._omega_speed / self._radius
            self._angle += w * dt
            c, s = math.cos(self._angle), math.sin(self._angle)
            R = self._radius
            r[0], r[1] = self._centre[0] + R * c, self._centre[1] + R * s
            v[0], v[1] = -R * w * s, R * w * c
        self._write_reference()

    def _track(self, now: float) -> None:
        if self.vis_valid:
            self._invalid_since = None
            ex, ey = self.vis_ex, self.vis_ey
            ez = self._centred_descent(ex, ey, self.vis_ez, self.z)
            self._target = (
                self.x + ex,
                self.y + ey,
                self.vx + self.vis_dex,
                self.vy + self.vis_dey,
            )
            dez = self.vis_dez if self.track_dez_source == 0 else -self.vz
            self._set_errors(ex, ey, ez, self.vis_dex, self.vis_dey, dez, self._track_clip(now))
            self.x_ref, self.y_ref, self.z_ref = self.x + ex, self.y + ey, self.z + self.ez
            return
        if self._invalid_since is None:
            self._invalid_since = now
            self._hold_z = self.z
        if self._target is None or now - self._invalid_since >= self.lost_time - 1e-12:
            return self._enter_lost(now, [self.x, self.y, self.z])
        # dead reckoning of the target during a short dropout, altitude held
        tx, ty, tvx, tvy = self._target
        tau = now - self._invalid_since
        self._ref = [tx + tvx * tau, ty + tvy * tau, self._hold_z]
        self._vref = [tvx, tvy, 0.0]
        # The same soft-start clip as with a valid estimate: a one-frame dropout must not
        # release the full error (a sudden tilt that swings the camera off the target).
        self._write_reference(self._track_clip(now))

    def _track_clip(self, now: float) -> float:
        """Horizontal error clip in track: grows at ``e_h_ramp`` from the start of tracking."""
        if self.e_h_ramp > 0.0:  # soft start: the tilt of the first approach stays small
            return min(self.e_h_max, self.e_h_ramp * (now - self._track_since))
        return self.e_h_max

    def _track_gps_free(self, t: float, dt: float) -> None:
        """TRACK with ``track_nav = 1``: reads no GPS input (fmus.parts.track_navigation)."""
        n, now = self._nav, t + dt
        vision = (self.vis_ex, self.vis_ey), (self.vis_dex, self.vis_dey)
        seen = n.track(dt, self.vis_frame, self.vis_valid, *vision, t, self.vis_time)
        z_hat, vz_hat = n.altitude.x
        if self.vis_valid:
            self._invalid_since = None
        elif self._invalid_since is None:
            self._invalid_since = now
            self._hold_z = z_hat
        if not seen or (
            self._invalid_since is not None and now - self._invalid_since >= self.lost_time - 1e-12
        ):
            # held on the navigation (this step's position: advanced above); the search
            # after it flies on GPS
            return self._enter_lost(now, [n.position[0], n.position[1], z_hat])
        ex, dex, _ = n.relative(0)
        ey, dey, _ = n.relative(1)
        if self.vis_valid:
            ez = self._centred_descent(ex, ey, self.vis_ez, z_hat)
        else:  # a short loss: the target dead-reckoned by the filters, altitude held
            ez = self._hold_z - z_hat
        x, y = n.position
        self._target = (x + ex, y + ey, n.velocity[0] + dex, n.velocity[1] + dey)
        self._set_errors(ex, ey, ez, dex, dey, -vz_hat, self._track_clip(now))
        self.x_ref, self.y_ref, self.z_ref = x + ex, y + ey, z_hat + self.ez
        self.ddx_d, self.ddy_d = n.feedforward()
        self.ddz_d = 0.0  # a ground target; z_d changes slowly
        self.nav_vx, self.nav_vy, self.nav_vz = n.velocity[0], n.velocity[1], vz_hat
