"""The Camera's image sensor (``render: 1``): render the grey image and detect the target in it.

FMI 2.0 cannot pass images between FMUs, so the image lives inside the Camera FMU: each frame,
:class:`ImageSensor` renders the 640 x 480 image of the ground, the target and the decoys
(:func:`estimators.imaging.scene.render`) from the camera's true pose and finds the target's four
vertices in it (:func:`estimators.imaging.detector.detect`). numpy only (docs/rendering.md).

The detector's two priors come from the camera's true pose (the Camera is the sensor model;
a real one would take them from the altimeter and the IMU):

* the expected side of the target in the level (virtual) image, ``fu 2 s / (O_c,z - zt)``;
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

from estimators.imaging.detector import Detection, detect, level_rotation, search_box
from estimators.imaging.scene import Decoy, Scene, place_decoys, render
from estimators.parameters import CameraIntrinsics, parameter

#: Step between the samples of the target's start line that the decoys keep clear of [m].
LINE_STEP = 0.25


@dataclass(frozen=True)
class RenderParameters:
    """The Camera's parameters of the rendered image and the detector (FMI parameters)."""

    render: int = parameter(
        0, "0 = exact projection of the vertices (eq 31-33), 1 = render an image and detect"
    )
    scene_seed: int = parameter(0, "seed of the ground texture, the image noise and the decoys")
    contrast: float = parameter(
        -70.0, "grey of the target (and decoys) minus the mean ground grey, < 0: dark", "DN"
    )
    image_noise: float = parameter(
        2.0, "standard deviation of the image's additive Gaussian noise", "DN"
    )
    blur: float = parameter(0.0, "standard deviation of the optics' Gaussian blur, 0 = sharp", "px")
    decoys: int = parameter(0, "number of decoys near the target's start position (render 1)")
    decoy_ring_min: float = parameter(
        1.2, "smallest distance of a decoy from the target's start", "m"
    )
    decoy_ring_max: float = parameter(
        3.0, "largest distance of a decoy from the target's start", "m"
    )
    decoy_clearance: float = parameter(
        1.0, "smallest distance of a decoy from the target's start line and the others", "m"
    )
    min_confidence: float = parameter(
        0.3, "smallest detection confidence accepted as the target (0..1)", "1"
    )


def without_decoys(params: RenderParameters) -> RenderParameters:
    """The same parameters with ``decoys = 0``."""
    return replace(params, decoys=0)


def start_line(xt: float, yt: float, psit: float, length: float) -> list[tuple[float, float]]:
    """Samples ``(xt, yt) + s (cos psit, sin psit)``, ``|s| <= length``, every LINE_STEP m."""
    count = int(math.ceil(length / LINE_STEP))
    c, s = math.cos(psit), math.sin(psit)
    return [(xt + k * LINE_STEP * c, yt + k * LINE_STEP * s) for k in range(-count, count + 1)]


def decoy_layout(params: RenderParameters, target_start, half_size: float) -> tuple[Decoy, ...]:
    """The decoys of the module docstring's rule; ``target_start = (xt, yt, psit)``."""
    if params.decoys <= 0:
        return ()
    xt, yt, psit = (float(v) for v in target_start)
    return place_decoys(
        params.scene_seed,
        centre=(xt, yt),
        count=int(params.decoys),
        ring=(params.decoy_ring_min, params.decoy_ring_max),
        keep_out=start_line(xt, yt, psit, params.decoy_ring_max + 1.0),
        clearance=params.decoy_clearance,
        half_size=half_size,
        contrast=params.contrast,
    )


def scene_of(params: RenderParameters, target_start, half_size: float) -> Scene:
    """The rendered scene of a Camera with these parameters and target start ``(xt, yt,
    psit)`` (what the animation re-renders from a run's parameters and first recorded row)."""
    return Scene(
        seed=int(params.scene_seed),
        half_size=half_size,
        contrast=params.contrast,
        noise=params.image_noise,
        blur=params.blur,
        decoys=decoy_layout(params, target_start, half_size),
    )


def check_parameters(params: RenderParameters) -> list[tuple[str, str, object]]:
    """``(name, expected, value)`` of every bad parameter (the Camera raises on the first)."""
    bad = []
    if params.render not in (0, 1):
        bad.append(("render", "0 or 1", params.render))
    if not (math.isfinite(params.contrast) and abs(params.contrast) >= 1.0):
        bad.append(("contrast", "a finite number with |contrast| >= 1", params.contrast))
    for name in ("image_noise", "blur", "decoy_ring_min", "decoy_clearance"):
        value = getattr(params, name)
        if not (math.isfinite(value) and value >= 0.0):
            bad.append((name, "a finite number >= 0", value))
    ring_max = params.decoy_ring_max
    if not (math.isfinite(ring_max) and ring_max >= params.decoy_ring_min):
        bad.append(("decoy_ring_max", "a finite number >= decoy_ring_min", ring_max))
    if params.decoys < 0:
        bad.append(("decoys", "an integer >= 0", params.decoys))
    if not 0.0 <= params.min_confidence <= 1.0:
        bad.append(("min_confidence", "a number in [0, 1]", params.min_confidence))
    return bad


class ImageSensor:
    """Render one frame and detect the target in it, keeping the last detection (the region
    of interest and the vertex order of the next frame).

    With a previous detection (and no blur) only the detector's region of interest is
    rendered first (:func:`estimators.imaging.detector.search_box`, plus the pixels the corner fit
    reads next to it); when the target is found there with enough confidence the frame is
    done, otherwise the whole image is rendered and searched. Both give exactly the
    detection of a whole rendered image (``render`` of a window is pixel for pixel the whole
    image's; ``detect`` with ``full_search=False`` reads no pixel outside it), at a tenth of
    the rendering cost while tracking.
    """

    def __init__(self, params: RenderParameters, cam: CameraIntrinsics, scene: Scene):
        self.params = params
        self.cam = cam
        self.scene = scene
        self.edge_band = 2.0 + 2.5 * scene.blur  # docs/rendering.md "Limits"
        self.previous: Detection | None = None
        self.windowed = 0  # frames done on the region of interest alone (a statistic)

    def image(self, R_c, O_c, target_pose, frame_index: int, window=None) -> np.ndarray:
        """The uint8 (height, width) image of this frame (only ``window`` when given)."""
        return render(self.scene, R_c, O_c, target_pose, self.cam, frame_index, window)

    def expected_side(self, O_c, zt: float) -> float | None:
        """The target's side in the level image, ``fu 2 s / (O_c,z - zt)`` [px], or None."""
        height = float(O_c[2]) - float(zt)
        return self.cam.fu * 2.0 * self.scene.half_size / height if height > 1e-6 else None

    def detect(self, image: np.ndarray, R_c, side: float, full_search: bool = True) -> Detection:
        """The target's vertices in ``image``; remembers a detection as ``previous``."""
        found = detect(
            image,
            side,
            contrast=self.scene.contrast,
            intrinsics=self.cam,
            R_vc=level_rotation(R_c),
            previous=self.previous,
            min_confidence=self.params.min_confidence,
            edge_band=self.edge_band,
            full_search=full_search,
        )
        if found.detected:
            self.previous = found
        return found

    def capture(self, R_c, O_c, target_pose, frame_index: int) -> Detection:
        """Render this frame and detect the target in it (the class docstring)."""
        R_c, O_c = np.asarray(R_c, dtype=float), np.asarray(O_c, dtype=float)
        side = self.expected_side(O_c, target_pose[2])
        if side is None:
            return Detection(False, reason="the camera is not above the target plane")
        shape = (int(self.cam.height), int(self.cam.width))
        box = search_box(self.previous, side, shape)
        if box is not None and self.scene.blur <= 0.0:
            pad = int(math.ceil(self.edge_band)) + 3  # the corner fit's margin, and one more
            window = (box[0] - pad, box[1] + pad, box[2] - pad, box[3] + pad)
            image = self.image(R_c, O_c, target_pose, frame_index, window)
            found = self.detect(image, R_c, side, full_search=False)
            if found.detected:
                self.windowed += 1
                return found
        image = self.image(R_c, O_c, target_pose, frame_index)
        return self.detect(image, R_c, side)
