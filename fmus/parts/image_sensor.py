"""The Camera's image sensor (``render: 1``): render the grey image and detect the target in it.

FMI 2.0 cannot pass images between FMUs, so the image lives inside the Camera FMU: each frame,
:class:`ImageSensor` renders the 640 x 480 image of the ground, the target and the decoys
(:func:`estimators.imaging.scene.render`) from the camera's true pose and finds the target's four
vertices in it (:func:`estimators.imaging.detector.detect`). numpy only (docs/rendering.md).

The detector sees only what a real UAV knows (estimators/imaging/detector.py): the image,
the calibrated intrinsics and lens, and two priors, from the Camera's inputs with
``prior_source = 1`` (the altimeter ``alt_prior`` and the attitude estimate ``phi_prior``,
``theta_prior``) or, with ``prior_source = 0`` (the fallback of configs that do not wire
them), from the true pose:

* the expected side of the target in the level (virtual) image, ``fu 2 s / h`` with ``h`` the
  camera's height above the target's plane (the altimeter's height of the UAV plus the
  camera's offset, the target on the ground);
* the rotation from the camera to a level camera, ``R_vc = level_rotation(R_c)`` (eq 37).

Decoys (:func:`decoy_layout`): ``decoys`` objects placed by :func:`estimators.imaging.scene.
place_decoys` (kinds in turn: rectangle, large square, disc, small square; seeded by
``scene_seed``) at ``decoy_ring_min`` to ``decoy_ring_max`` metres from the target's start
position ``(xt, yt)`` (the Camera's target input at its first step: in initialization the
inputs are still the target's start values, so image 0 has no decoys), and at least
``decoy_clearance`` metres from the target's start line: the points
``(xt, yt) + s (cos psit, sin psit)`` for ``|s| <= decoy_ring_max + 1`` m, i.e. the path of a
target that goes straight on along its start heading ``psit``. A turning target's path leaves
that line by about ``s^2 / (2 R)`` (``R`` its turn radius: 0.75 m at ``s`` = 3 m for the
paper's 6 m circle), so the clearance also keeps the decoys off a gently turning path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from estimators.imaging.decoys import MAX_OBJECTS, place_clutter, place_twins
from estimators.imaging.detector import Detection, detect, level_rotation, read_margin, search_box
from estimators.imaging.fiducial import FAMILY
from estimators.imaging.lens import NO_DISTORTION
from estimators.imaging.scene import MAX_BLUR, Decoy, Scene, place_decoys, render
from estimators.parameters import CameraIntrinsics, LensDistortion, parameter

#: Step between the samples of the target's start line that the decoys keep clear of [m].
LINE_STEP = 0.25
#: Largest decoy ring radius [m] (the start line the decoys keep clear of is sampled every
#: LINE_STEP out to it), largest clearance [m], largest length or radius of the twins' path
#: [m] (sampled likewise): the parameters' ``max``.
MAX_RING = 50.0
MAX_CLEARANCE = 10.0
MAX_PATH = 200.0
#: Largest exposure time [s] (the motion kernel's size grows with it).
MAX_EXPOSURE = 0.05


@dataclass(frozen=True)
class RenderParameters:
    """The Camera's parameters of the rendered image and the detector (FMI parameters)."""

    render: int = parameter(
        0, "0 = exact projection of the vertices (eq 31-33), 1 = render an image and detect",
        "", 0, 1,
    )
    scene_seed: int = parameter(0, "seed of the ground texture, the image noise and the decoys")
    contrast: float = parameter(
        -70.0, "grey of the target (and decoys) minus the mean ground grey, < 0: dark", "DN"
    )
    texture_std: float = parameter(12.0, "standard deviation of the ground texture", "DN", 0.0,
                                   64.0)  # fmt: skip
    image_noise: float = parameter(
        2.0, "standard deviation of the image's additive Gaussian noise", "DN", 0.0, 32.0
    )
    salt_pepper: float = parameter(0.0, "share of the pixels set to 0 or 255", "1", 0.0, 0.2)
    blur: float = parameter(0.0, "standard deviation of the optics' Gaussian blur, 0 = sharp", "px",
                            0.0, MAX_BLUR)  # fmt: skip
    exposure: float = parameter(
        0.0, "exposure time: motion blur from the camera's motion during it", "s", 0.0,
        MAX_EXPOSURE,
    )
    light_gradient: float = parameter(0.0, "illumination change centre to edge", "1", 0.0, 0.8)
    shadow_depth: float = parameter(
        0.0, "share of the light a hard shadow takes (its edge through the target's start)",
        "1", 0.0, 0.9,
    )
    shadow_angle: float = parameter(0.0, "direction into the shadow on the ground", "rad")
    target_code: int = parameter(
        -1, "-1: the plain square of the paper; 0..7: the coded target with that code", "",
        -1, len(FAMILY) - 1,
    )
    decoys: int = parameter(0, "number of decoys near the target's start position (render 1)",
                            "", 0, MAX_OBJECTS)  # fmt: skip
    decoy_ring_min: float = parameter(
        1.2, "smallest distance of a decoy from the target's start", "m", 0.0, MAX_RING
    )
    decoy_ring_max: float = parameter(
        3.0, "largest distance of a decoy from the target's start", "m", 0.0, MAX_RING
    )
    decoy_clearance: float = parameter(
        1.0, "smallest distance of a decoy from the target's start line and the others", "m",
        0.0, MAX_CLEARANCE,
    )
    twins: int = parameter(
        0, "squares identical in outline to the target on its path (coded: other codes)", "",
        0, MAX_OBJECTS,
    )
    twin_turn_radius: float = parameter(
        0.0, "radius of the target's path the twins lie on, 0 = its start line", "m", 0.0,
        MAX_PATH,
    )
    twin_path_length: float = parameter(
        12.0, "length of the target's path ahead of its start the twins are spread on", "m",
        0.0, MAX_PATH,
    )
    clutter: int = parameter(0, "target-like dark blobs scattered around the target's start",
                             "", 0, MAX_OBJECTS)  # fmt: skip
    min_confidence: float = parameter(
        0.3, "smallest detection confidence accepted as the target", "1", 0.0, 1.0
    )
    prior_source: int = parameter(
        0, "detector priors: 0 = the true pose (fallback), 1 = alt_prior, phi_prior, theta_prior",
        "", 0, 1,
    )
    size_tolerance: float = parameter(
        0.3, "relative error of the altimeter's height the detector's size test allows", "1",
        0.0, 1.0,
    )


#: Largest gap [frames] between two detections, and from the last one, over which the
#: target's image velocity is extrapolated (beyond it the previous detection is used as is).
MAX_GAP = 3


@dataclass(frozen=True)
class Calibration:
    """The optics the estimating side believes (FMI parameters of the Camera): with
    ``calibrated = 0`` the true ones (the Camera's ``f kx ky u0 n0 k1 k2 p1 p2 k3``), with 1
    these (a calibration's slightly wrong values; docs/rendering.md "Lens distortion")."""

    calibrated: int = parameter(
        0, "0: the detector knows the true optics; 1: it uses the calibrated cal_* values",
        "", 0, 1,
    )
    cal_f: float = parameter(0.004, "calibrated focal length", "m")
    cal_kx: float = parameter(125000.0, "calibrated pixels per metre along u", "px/m")
    cal_ky: float = parameter(125000.0, "calibrated pixels per metre along n", "px/m")
    cal_u0: float = parameter(320.0, "calibrated principal point u", "px")
    cal_n0: float = parameter(240.0, "calibrated principal point n", "px")
    cal_k1: float = parameter(0.0, "calibrated radial distortion k1", "1")
    cal_k2: float = parameter(0.0, "calibrated radial distortion k2", "1")
    cal_p1: float = parameter(0.0, "calibrated tangential distortion p1", "1")
    cal_p2: float = parameter(0.0, "calibrated tangential distortion p2", "1")
    cal_k3: float = parameter(0.0, "calibrated radial distortion k3", "1")

    def optics(self, cam: CameraIntrinsics, lens: LensDistortion):
        """(intrinsics, lens) of the estimating side, given the true ones."""
        if not self.calibrated:
            return cam, lens
        return (
            replace(cam, f=self.cal_f, kx=self.cal_kx, ky=self.cal_ky, u0=self.cal_u0,
                    n0=self.cal_n0),
            LensDistortion(self.cal_k1, self.cal_k2, self.cal_p1, self.cal_p2, self.cal_k3),
        )  # fmt: skip


def without_decoys(params: RenderParameters) -> RenderParameters:
    """The same parameters without decoys, twins or clutter."""
    return replace(params, decoys=0, twins=0, clutter=0)


def start_line(xt: float, yt: float, psit: float, length: float) -> list[tuple[float, float]]:
    """Samples ``(xt, yt) + s (cos psit, sin psit)``, ``|s| <= length``, every LINE_STEP m."""
    count = int(math.ceil(length / LINE_STEP))
    c, s = math.cos(psit), math.sin(psit)
    return [(xt + k * LINE_STEP * c, yt + k * LINE_STEP * s) for k in range(-count, count + 1)]


def twin_path(params: RenderParameters, target_start) -> list[tuple[float, float]]:
    """The target's path the twins lie on: ``twin_path_length`` metres from its start along
    its start heading, straight or on the circle of ``twin_turn_radius`` (turning left)."""
    xt, yt, psit = (float(v) for v in target_start)
    count = max(2, int(math.ceil(params.twin_path_length / LINE_STEP)))
    out = []
    for k in range(1, count + 1):
        s = k * params.twin_path_length / count
        radius = params.twin_turn_radius
        if radius > 0.0:
            a = s / radius
            dx, dy = radius * math.sin(a), radius * (1.0 - math.cos(a))
        else:
            dx, dy = s, 0.0
        c, si = math.cos(psit), math.sin(psit)
        out.append((xt + c * dx - si * dy, yt + si * dx + c * dy))
    return out


def decoy_layout(params: RenderParameters, target_start, half_size: float) -> tuple[Decoy, ...]:
    """The decoys of the module docstring's rule, the twins on the target's path (coded with
    the family's other codes when the target is coded) and the clutter; ``target_start =
    (xt, yt, psit)``."""
    xt, yt, psit = (float(v) for v in target_start)
    out: list[Decoy] = []
    if params.decoys > 0:
        out += place_decoys(
            params.scene_seed,
            centre=(xt, yt),
            count=int(params.decoys),
            ring=(params.decoy_ring_min, params.decoy_ring_max),
            keep_out=start_line(xt, yt, psit, params.decoy_ring_max + 1.0),
            clearance=params.decoy_clearance,
            half_size=half_size,
            contrast=params.contrast,
        )
    if params.twins > 0:
        others = [k for k in range(len(FAMILY)) if k != params.target_code]
        codes = others if params.target_code >= 0 else ()
        out += place_twins(twin_path(params, target_start), int(params.twins), half_size,
                           params.contrast, codes, params.scene_seed)  # fmt: skip
    if params.clutter > 0:
        out += place_clutter(params.scene_seed, (xt, yt), int(params.clutter),
                             half_size=half_size, keep_out=[(xt, yt)], clearance=1.0)  # fmt: skip
    return tuple(out)


def scene_of(params: RenderParameters, target_start, half_size: float) -> Scene:
    """The rendered scene of a Camera with these parameters and target start ``(xt, yt,
    psit)`` (what the animation re-renders from a run's parameters and first recorded row)."""
    xt, yt, _ = (float(v) for v in target_start)
    return Scene(
        seed=int(params.scene_seed),
        half_size=half_size,
        contrast=params.contrast,
        texture_std=params.texture_std,
        noise=params.image_noise,
        blur=params.blur,
        decoys=decoy_layout(params, target_start, half_size),
        code_id=int(params.target_code),
        light_gradient=params.light_gradient,
        shadow_depth=params.shadow_depth,
        shadow_x=xt,
        shadow_y=yt,
        shadow_angle=params.shadow_angle,
        salt_pepper=params.salt_pepper,
    )


def check_parameters(params: RenderParameters) -> list[tuple[str, str, object]]:
    """``(name, expected, value)`` of every bad parameter (the Camera raises on the first);
    the parameters that size work have a stated maximum."""
    bad = []

    def need(ok: bool, name: str, expected: str) -> None:
        if not ok:
            bad.append((name, expected, getattr(params, name)))

    need(params.render in (0, 1), "render", "0 or 1")
    need(math.isfinite(params.contrast) and 1.0 <= abs(params.contrast) <= 255.0, "contrast",
         "a finite number with 1 <= |contrast| <= 255")  # fmt: skip
    for name in ("image_noise", "decoy_ring_min", "decoy_clearance", "twin_turn_radius",
                 "twin_path_length", "shadow_angle"):  # fmt: skip
        value = getattr(params, name)
        need(math.isfinite(value) and (value >= 0.0 or name == "shadow_angle"), name,
             "a finite number >= 0")  # fmt: skip
    need(0.0 <= params.texture_std <= 64.0, "texture_std", "0 to 64")
    need(0.0 <= params.blur <= MAX_BLUR, "blur", f"0 to {MAX_BLUR} px")
    need(0.0 <= params.exposure <= MAX_EXPOSURE, "exposure", f"0 to {MAX_EXPOSURE} s")
    need(0.0 <= params.salt_pepper <= 0.2, "salt_pepper", "0 to 0.2")
    need(0.0 <= params.light_gradient <= 0.8, "light_gradient", "0 to 0.8")
    need(0.0 <= params.shadow_depth <= 0.9, "shadow_depth", "0 to 0.9")
    need(-1 <= params.target_code < len(FAMILY), "target_code", f"-1 to {len(FAMILY) - 1}")
    ring_max = params.decoy_ring_max
    need(math.isfinite(ring_max) and ring_max >= params.decoy_ring_min, "decoy_ring_max",
         "a finite number >= decoy_ring_min")  # fmt: skip
    for name in ("decoys", "twins", "clutter"):
        need(0 <= getattr(params, name) <= MAX_OBJECTS, name, f"an integer 0 to {MAX_OBJECTS}")
    total = params.decoys + params.twins + params.clutter
    if total > MAX_OBJECTS:
        bad.append(("clutter", f"decoys + twins + clutter <= {MAX_OBJECTS}", total))
    need(0.0 <= params.min_confidence <= 1.0, "min_confidence", "a number in [0, 1]")
    need(params.prior_source in (0, 1), "prior_source", "0 or 1")
    need(0.0 < params.size_tolerance <= 1.0, "size_tolerance", "a number in (0, 1]")
    return bad


class ImageSensor:
    """Render one frame and detect the target in it, keeping the last detection (the region
    of interest, the temporal gate and the vertex order of the next frame).

    The image is rendered with the true optics (``cam``, ``lens``) and the detector works with
    the calibrated ones (``calibrated = (intrinsics, lens)``), so its vertices are ideal pixels
    of the calibrated camera. With a previous detection (and no blur or motion) only the
    detector's region of interest is rendered first (:func:`estimators.imaging.detector.
    search_box`, plus the pixels the corner fit reads next to it); when the target is found
    there with enough confidence the frame is done, otherwise the whole image is rendered and
    searched. Both give exactly the detection of a whole rendered image (``render`` of a
    window is pixel for pixel the whole image's; ``detect`` with ``full_search=False`` reads no
    pixel outside it), at a tenth of the rendering cost while tracking.
    """

    def __init__(self, params: RenderParameters, cam: CameraIntrinsics, scene: Scene,
                 lens: LensDistortion = NO_DISTORTION, calibrated=None):  # fmt: skip
        self.params = params
        self.cam = cam
        self.lens = lens
        self.calibrated = calibrated if calibrated is not None else (cam, lens)
        self.scene = scene
        self.previous: Detection | None = None
        self.history: list[tuple[int, Detection]] = []  # the last two (frame, detection)
        self.windowed = 0  # frames done on the region of interest alone (a statistic)

    def image(self, R_c, O_c, target_pose, frame_index: int, window=None,
              motion=(0.0, 0.0)) -> np.ndarray:  # fmt: skip
        """The uint8 (height, width) image of this frame (only ``window`` when given)."""
        return render(self.scene, R_c, O_c, target_pose, self.cam, frame_index, window,
                      distortion=self.lens, motion=motion)  # fmt: skip

    def expected_side(self, height: float) -> float | None:
        """The target's side in the level image, ``fu 2 s / h`` [px] (calibrated ``fu``), or
        None when ``h`` (the camera's height above the target's plane) is not positive."""
        if not (math.isfinite(height) and height > 1e-6):
            return None
        return self.calibrated[0].fu * 2.0 * self.scene.half_size / height

    def predicted(self, frame_index: int) -> Detection | None:
        """The previous detection moved on to ``frame_index`` at the image velocity of the
        last two detections (when they are at most MAX_GAP frames apart and the last at most
        MAX_GAP frames old); else the previous detection itself. The detector's region of
        interest, temporal gate and first corner guess while tracking."""
        if len(self.history) < 2 or self.previous is None:
            return self.previous
        (k0, d0), (k1, d1) = self.history
        if not (0 < k1 - k0 <= MAX_GAP and 0 < frame_index - k1 <= MAX_GAP):
            return self.previous
        rate = (frame_index - k1) / (k1 - k0)
        du = (np.mean(d1.u) - np.mean(d0.u)) * rate
        dn = (np.mean(d1.n) - np.mean(d0.n)) * rate
        return Detection(True, tuple(float(u + du) for u in d1.u),
                         tuple(float(n + dn) for n in d1.n), d1.confidence)  # fmt: skip

    def detect(self, image: np.ndarray, R_vc, side: float, full_search: bool = True,
               frame_index: int | None = None) -> Detection:  # fmt: skip
        """The target's vertices in ``image``; remembers a detection as ``previous``."""
        cam, lens = self.calibrated
        previous = self.previous if frame_index is None else self.predicted(frame_index)
        found = detect(
            image,
            side,
            polarity=-1 if self.scene.contrast < 0 else 1,
            intrinsics=cam,
            distortion=lens,
            R_vc=R_vc,
            previous=previous,
            min_confidence=self.params.min_confidence,
            code_id=int(self.params.target_code),
            size_tolerance=self.params.size_tolerance,
            full_search=full_search,
        )
        if found.detected:
            self.previous = found
            if frame_index is not None:
                self.history = [*self.history[-1:], (int(frame_index), found)]
        return found

    def capture(self, R_c, O_c, target_pose, frame_index: int, prior=None,
                motion=(0.0, 0.0)) -> Detection:  # fmt: skip
        """Render this frame and detect the target in it (the class docstring). ``prior =
        (height, R_vc)``: the camera's height above the target's plane and the camera-to-level
        rotation the detector is told; None: the true ones (``O_c,z - zt``, ``R_c``)."""
        R_c, O_c = np.asarray(R_c, dtype=float), np.asarray(O_c, dtype=float)
        if prior is None:
            prior = (float(O_c[2]) - float(target_pose[2]), level_rotation(R_c))
        height, R_vc = prior
        side = self.expected_side(height)
        if side is None:
            return Detection(False, reason="the camera is not above the target plane")
        shape = (int(self.cam.height), int(self.cam.width))
        box = search_box(self.predicted(frame_index), side, shape)
        still = self.scene.blur <= 0.0 and math.hypot(*motion) <= 1e-3
        if box is not None and still:
            # the corner fit's margin, one more pixel, and the lens's displacement between
            # the calibrated ideal coordinates of the box and the raw image
            pad = read_margin(side) + 1 + (0 if self.lens.is_zero else 16)
            window = (box[0] - pad, box[1] + pad, box[2] - pad, box[3] + pad)
            image = self.image(R_c, O_c, target_pose, frame_index, window)
            found = self.detect(image, R_vc, side, full_search=False, frame_index=frame_index)
            if found.detected:
                self.windowed += 1
                return found
        image = self.image(R_c, O_c, target_pose, frame_index, motion=motion)
        return self.detect(image, R_vc, side, frame_index=frame_index)
