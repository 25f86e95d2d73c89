"""The downward monocular camera of section 4.1 and its coverage area of section 4.2.

Frames (docs/conventions.md, docs/camera_and_target.md): inertial x, y horizontal, z up; body
x forward, y left, z up, R = Rz(psi) Ry(theta) Rx(phi). The camera sits at the body-frame offset
(cam_x, cam_y, cam_z), by default ``estimators.geometry.CAMERA_MOUNT`` (5 cm below the centre of
mass); with zero mount angles
its axes are x_cam = x_body, y_cam = -y_body, z_cam = -z_body (optical axis down). The mount
angles rotate the camera in the body frame before that flip:

    R_c = R(phi, theta, psi) Rz(cam_yaw) Ry(cam_pitch) Rx(cam_roll) diag(1, -1, -1)
    O_c = (x, y, z) + R(phi, theta, psi) (cam_x, cam_y, cam_z)

(the columns of R_c are the camera axes in the inertial frame). Target vertex i, at
(sx_i, sy_i, 0) in the target frame (paper order (+s,+s), (-s,+s), (-s,-s), (+s,-s)):

    P_i = (xt, yt, zt) + Rz(psit) (sx_i, sy_i, 0)
    cP_i = R_c^T (P_i - O_c)                                  (eq 31)
    xm_i = f X_i / Z_i,  ym_i = f Y_i / Z_i                     (eq 32)
    u_i = kx xm_i + u0,  n_i = ky ym_i + n0                     (eq 33)

plus seeded Gaussian noise of standard deviation ``pixel_noise`` on every pixel coordinate,
then optional rounding. Vertex i is visible when it is in front of the camera (Z_i > 1e-6 m),
the camera is above the ground plane (O_c,z > 0) and the pixel lies in the image,
0 <= u_i <= width and 0 <= n_i <= height (u runs along x_cam and the image width). A vertex
that is not in front keeps its last pixel values (u0, n0 before any), so no output is ever
NaN or the result of a division by zero.

With ``render = 1`` (fmus/parts/image_sensor.py, docs/rendering.md) the Camera instead renders its
grey image from the same pose and detects the target's vertices in it; the outputs keep their
meaning (``u_i, n_i`` the detected vertices, ``vis_i`` detected and in the image, ``visible``
all four) and ``detected``, ``detection_confidence`` say what the detector found (with
``render = 0``: ``detected = visible``). The pixel noise is not drawn then; with ``render = 0``
nothing of the image is computed and the outputs are those of the projection above.

Sample-and-hold: images are taken at t0 + k / frame_rate (t0 = start time, k = 0, 1, ...).
The frame index is computed from the step end time, k = floor((t + dt - t0) frame_rate + 1e-6),
never accumulated, so it does not drift; all outputs (pixels, flags, coverage area) change only
when k changes, and ``frame`` outputs k. An image is computed from the inputs of the step in
which its time falls (the pose at most one step earlier). Timing (fmus/parts/frame_delay.py):
the outputs of image k, computed from the pose at its exposure time ``t_k = t0 + k /
frame_rate`` (output ``exposure_time``), appear ``latency`` seconds later (exposure, readout and
detection); ``latency = 0`` outputs them in the step they are taken. Image 0, taken at
initialization, is output at once (the start values: the vehicle is at rest there).

Coverage area (section 4.2, from geometry instead of the garbled eq 34-35): the rays through
the four image corners (0, 0), (width, 0), (width, height), (0, height),
d = R_c ((u - u0) / (kx f), (n - n0) / (ky f), 1), are intersected with the ground z = 0:
G = O_c - (O_c,z / d_z) d. The footprint is the quadrilateral G_1..G_4; (x_cca, y_cca) is its
area centroid; dx_cov and dy_cov are its extents along the UAV heading h = (cos psi, sin psi)
and the right-hand axis r = (sin psi, -cos psi); r_cca = min(dx_cov, dy_cov) / 2 (eq 36, the
inscribed radius); in_cca when |(xt, yt) - (x_cca, y_cca)| <= r_cca. At level attitude
dx_cov = 2 h tan(fov/2), tan(fov/2) = width / (2 kx f), and dy_cov = 2 h tan(fov'/2),
tan(fov'/2) = height / (2 ky f), h the camera height. When the camera is not above the ground
or a corner ray does not point down (the horizon is in the image) the footprint is unbounded:
cca_valid = false, the centre is the point below the camera, the extents and r_cca are 0 and
in_cca is false. ``r_cca_level`` is r_cca of the same camera with the UAV level (phi = theta
= 0) at its present position and heading: the coverage of hover, which the search circle is
sized by.
"""

from __future__ import annotations

import math
import random

import numpy as np

from estimators.geometry import (
    CAMERA_MOUNT,
    TARGET_HALF_SIDE,
    apply,
    apply_transpose,
    matmul,
    rotation_zyx,
    target_vertices,
)
from estimators.imaging.detector import level_rotation
from estimators.imaging.lens import distort_pixels, undistort_pixels
from estimators.parameters import CameraIntrinsics, LensDistortion
from estimators.vision import footprint

from .model import (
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
from .parts.frame_delay import FrameDelay
from .parts.image_sensor import (
    Calibration,
    ImageSensor,
    RenderParameters,
    check_parameters,
    scene_of,
    without_decoys,
)

#: Smallest depth of a point counted as in front of the camera [m].
Z_MIN = 1e-6
#: Most images per second (one per base step of 1 ms) [Hz]; largest pixel noise [px].
MAX_FRAME_RATE, MAX_PIXEL_NOISE = 1000.0, 1e5

#: The pinhole intrinsics (eq 33), shared with the VisionEstimator (same names, defaults).
INTRINSICS = parameter_vars(CameraIntrinsics)
#: The rendered image and the detector (fmus.parts.image_sensor), used with render = 1.
RENDERING = parameter_vars(RenderParameters)
#: The true lens (Brown-Conrady) and the optics the estimating side believes.
LENS = parameter_vars(LensDistortion)
CALIBRATION = parameter_vars(Calibration)

VARIABLES = (
    *inputs("UAV true position (inertial)", "x y z", "m"),
    *inputs("UAV true attitude (ZYX Euler angles)", "phi theta psi", "rad"),
    *inputs("target position (inertial)", "xt yt zt", "m"),
    Var("psit", "input", 0.0, "target heading", "rad"),
    Var("alt_prior", "input", 0.0, "altimeter: UAV height above the ground (prior_source 1)", "m"),
    Var("phi_prior", "input", 0.0, "attitude estimate: roll (prior_source 1)", "rad"),
    Var("theta_prior", "input", 0.0, "attitude estimate: pitch (prior_source 1)", "rad"),
    *INTRINSICS,
    *LENS,
    *CALIBRATION,
    Var("cam_x", PARAMETER, CAMERA_MOUNT[0], "camera offset x in the body frame", "m"),
    Var("cam_y", PARAMETER, CAMERA_MOUNT[1], "camera offset y in the body frame", "m"),
    Var("cam_z", PARAMETER, CAMERA_MOUNT[2], "camera offset z in the body frame (below the CoM)",
        "m"),
    Var("cam_roll", PARAMETER, 0.0, "mount angle about x_body (before the flip)", "rad"),
    Var("cam_pitch", PARAMETER, 0.0, "mount angle about y_body (before the flip)", "rad"),
    Var("cam_yaw", PARAMETER, 0.0, "mount angle about z_body (before the flip)", "rad"),
    Var("pixel_noise", PARAMETER, 0.0, "pixel noise std, 0 = exact", "px", high=MAX_PIXEL_NOISE),
    Var("round_pixels", PARAMETER, False, "round the pixel coordinates", type=bool),
    Var("frame_rate", PARAMETER, 30.0, "images per second", "Hz", high=MAX_FRAME_RATE),
    Var("latency", PARAMETER, 0.03,
        "exposure-to-output latency: image k's outputs appear at its exposure time + this", "s"),
    Var("seed", PARAMETER, 0, "seed of the pixel noise", type=int),
    Var("half_size", PARAMETER, TARGET_HALF_SIDE, "half side of the square target", "m"),
    *RENDERING,
    *outputs("vertex pixel coordinate u (along x_cam)", "u1 u2 u3 u4", "px", start=320.0),
    *outputs("vertex pixel coordinate n (along y_cam)", "n1 n2 n3 n4", "px", start=240.0),
    *outputs("vertex visible (in front and in the image)", "vis1 vis2 vis3 vis4", type=bool),
    Var("visible", OUTPUT, False, "all four vertices visible", type=bool),
    Var("frame", OUTPUT, 0, "index of the latest image (changes when a new one arrives)", type=int),
    Var("exposure_time", OUTPUT, 0.0, "when the latest image was exposed, t0 + frame / frame_rate",
        "s"),
    Var("x_cca", OUTPUT, 0.0, "coverage area centre x (footprint centroid)", "m"),
    Var("y_cca", OUTPUT, 0.0, "coverage area centre y (footprint centroid)", "m"),
    Var("dx_cov", OUTPUT, 0.0, "footprint extent along the UAV heading", "m"),
    Var("dy_cov", OUTPUT, 0.0, "footprint extent along the UAV right axis", "m"),
    Var("r_cca", OUTPUT, 0.0, "coverage circle radius min(dx_cov, dy_cov)/2 (eq 36)", "m"),
    Var(
        "r_cca_level",
        OUTPUT,
        0.0,
        "r_cca with the UAV level at its present position and heading (eq 36)",
        "m",
    ),
    Var("in_cca", OUTPUT, False, "target centre inside the coverage circle", type=bool),
    Var("cca_valid", OUTPUT, False, "footprint bounded (all corner rays hit z = 0)", type=bool),
    Var("detected", OUTPUT, False, "target found in the image (render 0: = visible)", type=bool),
    Var("detection_confidence", OUTPUT, 0.0, "confidence of the detection (0..1)", "1"),
    Var("scene_xt0", OUTPUT, 0.0, "target x at the first step (the decoys' anchor)", "m"),
    Var("scene_yt0", OUTPUT, 0.0, "target y at the first step (the decoys' anchor)", "m"),
    Var("scene_psit0", OUTPUT, 0.0, "target heading at the first step (the decoys' anchor)", "rad"),
)


#: the outputs of one image (held by the latency, fmus/parts/frame_delay.py), exposure_time aside
_TIMED = tuple(v.name for v in VARIABLES if v.causality == OUTPUT
               and v.name not in ("exposure_time", "scene_xt0", "scene_yt0", "scene_psit0"))


class CameraModel(Model):
    """Pinhole camera (eq 31-33) below the UAV, sampled at frame_rate, and its coverage area."""

    description = "Downward pinhole camera (eq 31-33) and camera coverage area (section 4.2)"
    VARIABLES = VARIABLES

    def initialize(self) -> None:
        require_positive(self, "f", "kx", "ky", "frame_rate")
        require(self.width > 0, "width", "an integer > 0", self.width)
        require(self.height > 0, "height", "an integer > 0", self.height)
        require_non_negative(self, "pixel_noise", "half_size", "latency")
        for name in ("u0", "n0", "cam_x", "cam_y", "cam_z", "cam_roll", "cam_pitch", "cam_yaw"):
            value = getattr(self, name)
            require(math.isfinite(value), name, "a finite number", value)
        self._rng = random.Random(self.seed)
        self._mount = matmul(rotation_zyx(self.cam_roll, self.cam_pitch, self.cam_yaw),
                             footprint.FLIP)
        for name, expected, value in check_parameters(table_values(RenderParameters, self)):
            require(False, name, expected, value)
        for name in ("k1", "k2", "p1", "p2", "k3", "cal_k1", "cal_k2", "cal_p1", "cal_p2",
                     "cal_k3", "cal_u0", "cal_n0"):  # fmt: skip
            value = getattr(self, name)
            require(math.isfinite(value), name, "a finite number", value)
        require_positive(self, "cal_f", "cal_kx", "cal_ky")
        require(self.calibrated in (0, 1), "calibrated", "0 or 1", self.calibrated)
        self._cam = table_values(CameraIntrinsics, self)
        self._lens = table_values(LensDistortion, self)
        self._optics = table_values(Calibration, self).optics(self._cam, self._lens)
        self._exact = self._lens.is_zero and self._optics == (self._cam, self._lens)
        self._state = self._past = None
        self._pixels = [(self.u0, self.n0)] * 4
        self._frame = 0
        self._t0 = None
        self._delay = None
        self._sensor = None
        if self.render:
            params = table_values(RenderParameters, self)
            # no decoys in image 0: they are placed at the first step (place_decoys)
            scene = scene_of(without_decoys(params), (0.0, 0.0, 0.0), self.half_size)
            self._sensor = ImageSensor(params, self._cam, scene, self._lens, self._optics)
        self.capture()  # image 0 is output at once: the start values (the vehicle at rest)
        if self.latency > 0.0:  # every later image latency seconds after its exposure
            self._delay = FrameDelay(self.latency)
            self._shown = (self.exposure_time, tuple(getattr(self, n) for n in _TIMED))

    def place_decoys(self) -> None:
        """At the first step: the target's start pose is this step's input (in initialization
        the inputs are still the target's start values); the decoys are placed around it
        (fmus/parts/image_sensor.py) and it is output as scene_xt0, scene_yt0, scene_psit0."""
        self.scene_xt0, self.scene_yt0, self.scene_psit0 = self.xt, self.yt, self.psit
        if self._sensor is not None and self.decoys > 0:
            start = (self.xt, self.yt, self.psit)
            self._sensor.scene = scene_of(self._sensor.params, start, self.half_size)

    # -- geometry ------------------------------------------------------------------------------

    def pose(self, phi: float | None = None, theta: float | None = None):
        """(R_c, O_c): camera axes (columns) and camera origin in the inertial frame; with
        ``phi``, ``theta`` given, those of the UAV at that roll and pitch instead of its own."""
        phi = self.phi if phi is None else phi
        theta = self.theta if theta is None else theta
        r = rotation_zyx(phi, theta, self.psi)
        rc = matmul(r, self._mount)
        off = apply(r, (self.cam_x, self.cam_y, self.cam_z))
        return rc, (self.x + off[0], self.y + off[1], self.z + off[2])

    def vertices(self):
        """The target's four vertices in the inertial frame, paper order."""
        return target_vertices(self.xt, self.yt, self.zt, self.psit, self.half_size)

    def project(self, rc, oc, point):
        """(eq 31) camera coordinates (X, Y, Z) of an inertial point: R_c^T (P - O_c)."""
        return apply_transpose(rc, (point[0] - oc[0], point[1] - oc[1], point[2] - oc[2]))

    def capture(self) -> None:
        """Take one image: pixels, visibility flags and the coverage area from the inputs."""
        rc, oc = self.pose()
        if self._sensor is None:
            self._project(rc, oc)
        else:
            self._detect(rc, oc)
        self.frame = self._frame
        self.exposure_time = (self._t0 or 0.0) + self._frame / self.frame_rate
        self._coverage(rc, oc)
        if self._delay is not None:  # out at exposure_time + latency; until then the last
            self._delay.push(self.exposure_time, tuple(getattr(self, n) for n in _TIMED))
            self.exposure_time, shown = self._shown
            self.__dict__.update(zip(_TIMED, shown))

    def _project(self, rc, oc) -> None:
        """render = 0: the exact projection of the vertices (eq 31-33) plus the pixel noise."""
        above = oc[2] > 0.0
        noise, gauss = self.pixel_noise, self._rng.gauss
        fu, fn = self.kx * self.f, self.ky * self.f
        flags = []
        for i, point in enumerate(self.vertices()):
            X, Y, Z = self.project(rc, oc, point)
            du = gauss(0.0, noise) if noise else 0.0
            dn = gauss(0.0, noise) if noise else 0.0
            if Z > Z_MIN:
                u = fu * X / Z + self.u0 + du  # (eq 32-33) u = kx f X / Z + u0
                n = fn * Y / Z + self.n0 + dn  # (eq 32-33) n = ky f Y / Z + n0
                if not self._exact:
                    u, n = self._through_lens(u - du, n - dn, du, dn)
                if self.round_pixels:
                    u, n = float(round(u)), float(round(n))
                self._pixels[i] = (u, n)
                flags.append(above and 0.0 <= u <= self.width and 0.0 <= n <= self.height)
            else:
                flags.append(False)  # behind the camera: the pixels hold their last values
        (self.u1, self.n1), (self.u2, self.n2), (self.u3, self.n3), (self.u4, self.n4) = (
            self._pixels
        )
        self.vis1, self.vis2, self.vis3, self.vis4 = flags
        self.visible = self.detected = all(flags)
        self.detection_confidence = 1.0 if self.visible else 0.0

    def _through_lens(self, u: float, n: float, du: float, dn: float):
        """An ideal pixel seen through the true lens (distorted), with the pixel noise added
        there, and corrected by the calibrated lens (undistorted into the calibrated camera's
        ideal pixels): what the estimating side gets (docs/rendering.md "Lens distortion")."""
        ru, rn = distort_pixels(u, n, self._cam, self._lens)
        cam, lens = self._optics
        iu, inn = undistort_pixels(float(ru) + du, float(rn) + dn, cam, lens)
        return float(iu), float(inn)

    def _priors(self, rc, oc):
        """(height of the camera above the target's plane, R_vc) the detector is told: with
        prior_source 1 from the altimeter and the attitude estimate (the camera's offset
        turned by the estimated attitude, the target on the ground), else the true pose."""
        if not self.prior_source:
            return oc[2] - self.zt, level_rotation(np.asarray(rc))
        r = rotation_zyx(self.phi_prior, self.theta_prior, 0.0)
        height = self.alt_prior + apply(r, (self.cam_x, self.cam_y, self.cam_z))[2]
        return height, level_rotation(np.asarray(matmul(r, self._mount)))

    def _motion(self):
        """The image displacement of the target's centre during the exposure [px]: its
        projection from the pose now and from the pose ``exposure`` seconds earlier (the
        UAV's pose extrapolated back from the last step's change)."""
        if self.exposure <= 0.0 or self._past is None:
            return (0.0, 0.0)
        (prev, dt), now = self._past, self._state
        back = self.exposure / dt if dt > 0.0 else 0.0
        earlier = [v - (v - p) * back for v, p in zip(now, prev)]
        centre = (self.xt, self.yt, self.zt)
        pixels = []
        for x, y, z, phi, theta, psi in (now, earlier):
            r = rotation_zyx(phi, theta, psi)
            rc = matmul(r, self._mount)
            off = apply(r, (self.cam_x, self.cam_y, self.cam_z))
            X, Y, Z = self.project(rc, (x + off[0], y + off[1], z + off[2]), centre)
            if Z <= Z_MIN:
                return (0.0, 0.0)
            pixels.append((self._cam.fu * X / Z, self._cam.fn * Y / Z))
        return (pixels[0][0] - pixels[1][0], pixels[0][1] - pixels[1][1])

    def _detect(self, rc, oc) -> None:
        """render = 1: render the image and detect the target's vertices in it; a vertex is
        visible when the target is detected and the vertex lies in the image."""
        target = (self.xt, self.yt, self.zt, self.psit)
        found = self._sensor.capture(rc, oc, target, self._frame, self._priors(rc, oc),
                                     self._motion())  # fmt: skip
        flags = [False] * 4
        if found.detected:
            self._pixels = list(zip(found.u, found.n))
            above = oc[2] > 0.0
            flags = [above and 0.0 <= u <= self.width and 0.0 <= n <= self.height
                     for u, n in self._pixels]  # fmt: skip
        (self.u1, self.n1), (self.u2, self.n2), (self.u3, self.n3), (self.u4, self.n4) = (
            self._pixels
        )
        self.vis1, self.vis2, self.vis3, self.vis4 = flags
        self.detected = found.detected
        self.visible = found.detected and all(flags)
        self.detection_confidence = found.confidence

    def _coverage(self, rc, oc) -> None:
        """Section 4.2 from geometry: the footprint of the image on z = 0 (module docstring)."""
        corners = footprint.corners(rc, oc, self._cam)
        # The same footprint with the UAV level at its present position and heading: the
        # search circle's radius is latched from it, so that it does not depend on the tilt
        # of the moment (Fig. 1: the circle is sized by the camera's coverage in hover).
        level_corners = footprint.corners(*self.pose(0.0, 0.0), self._cam)
        self.r_cca_level = (0.5 * min(footprint.extents(level_corners, self.psi))
                            if level_corners else 0.0)  # fmt: skip
        if not corners:
            self.x_cca, self.y_cca = oc[0], oc[1]
            self.dx_cov = self.dy_cov = self.r_cca = 0.0
            self.in_cca = self.cca_valid = False
            return
        # Area centroid of the quadrilateral (shoelace formula).
        area = cx = cy = 0.0
        for (x0, y0), (x1, y1) in zip(corners, corners[1:] + corners[:1]):
            cross = x0 * y1 - x1 * y0
            area += cross
            cx += (x0 + x1) * cross
            cy += (y0 + y1) * cross
        if abs(area) > 1e-12:
            self.x_cca, self.y_cca = cx / (3.0 * area), cy / (3.0 * area)
        else:
            self.x_cca = sum(c[0] for c in corners) / 4.0
            self.y_cca = sum(c[1] for c in corners) / 4.0
        self.dx_cov, self.dy_cov = footprint.extents(corners, self.psi)
        self.r_cca = 0.5 * min(self.dx_cov, self.dy_cov)  # (eq 36) inscribed radius
        dist = math.hypot(self.xt - self.x_cca, self.yt - self.y_cca)
        self.in_cca = dist <= self.r_cca
        self.cca_valid = True

    def image(self, frame_index: int | None = None):
        """The rendered uint8 image (height, width) of the current inputs, or None with
        render = 0 (the same pure functions as a frame; ``frame_index`` selects the noise)."""
        if self._sensor is None:
            return None
        rc, oc = self.pose()
        target = (self.xt, self.yt, self.zt, self.psit)
        index = self._frame if frame_index is None else int(frame_index)
        return self._sensor.image(np.asarray(rc), np.asarray(oc), target, index)

    # -- stepping ------------------------------------------------------------------------------

    def step(self, t: float, dt: float) -> None:
        state = (self.x, self.y, self.z, self.phi, self.theta, self.psi)
        if self._state is not None and state != self._state:
            self._past = (self._state, dt)  # the pose one step ago, for the motion blur
        self._state = state
        if self._t0 is None:
            self._t0 = t
            self.place_decoys()
            if self._frame == 0:  # image 0 was taken at initialization, at the start
                self.exposure_time = t
                if self._delay is not None:
                    self._shown = (t, self._shown[1])
        k = math.floor((t + dt - self._t0) * self.frame_rate + 1e-6)
        if k > self._frame:
            self._frame = k
            self.capture()
        if self._delay is not None:
            released = self._delay.due(t + dt)
            if released is not None:
                self._shown = released
                self.exposure_time, shown = released
                self.__dict__.update(zip(_TIMED, shown))
