"""The camera's image on the page, rendered in the view's process from a recorded row.

For a run whose Camera renders (``render: 1``), :class:`CameraImages` renders the image of a
row with the Camera's own model (:class:`fmus.camera.CameraModel`: the same renderer,
:func:`estimators.imaging.scene.render`, and the scene of the config's camera parameters,
its decoys placed around the recorded ``camera.scene_*`` anchor) and encodes it as JPEG.
The pose is the recorded one (the record interval is finer than the frames: the pose is at
most half a record interval off the frame's). Without ``render: 1`` the page draws the
projected target itself from the recorded pixels (:meth:`CameraImages.describe` says which).
"""

from __future__ import annotations

import io

import numpy as np

from ..mission.spec import MissionSpec

POSE = {"uav": ("x", "y", "z", "phi", "theta", "psi"), "target": ("xt", "yt", "zt", "psit")}
ANCHOR = ("xt", "yt", "psit")
#: JPEG quality of the images sent to the browser.
QUALITY = 80


def camera_model(values: dict):
    """A :class:`fmus.camera.CameraModel` with the camera parameters ``values`` (those it
    knows), initialized."""
    from fmus.camera import CameraModel

    known = {v.name for v in CameraModel.VARIABLES}
    camera = CameraModel(**{k: v for k, v in values.items() if k in known})
    camera.initialize()
    return camera


def describe(values: dict | None) -> dict:
    """The page's camera: image ``width``, ``height`` and whether it ``renders``."""
    camera = camera_model(values or {})
    renders = bool(int((values or {}).get("render", 0)) == 1)
    return {"width": int(camera.width), "height": int(camera.height), "renders": renders}


class CameraImages:
    """JPEG images of a rendering camera from recorded rows (see the module docstring)."""

    def __init__(self, names: list[str], spec: MissionSpec, values: dict):
        self.camera = camera_model(values)
        index = {n: i for i, n in enumerate(names)}
        self.pose = [(n, index[spec.column(role, n)]) for role, ns in POSE.items() for n in ns]
        self.frame = index[spec.column("camera", "frame")]
        self.anchor = [(n, index.get(spec.column("camera", f"scene_{n}0"))) for n in ANCHOR]
        self.placed = None

    @classmethod
    def of(cls, names: list[str], spec: dict | None, values: dict | None):
        """The images of a run whose camera renders and whose rows have its pose, or None."""
        if spec is None or not values or int(values.get("render", 0)) != 1:
            return None
        mission = MissionSpec.from_dict(spec)
        needed = [mission.column(role, n) for role, ns in POSE.items() for n in ns]
        if any(n not in names for n in [*needed, mission.column("camera", "frame")]):
            return None
        return cls(names, mission, values)

    def image(self, row: np.ndarray) -> np.ndarray:
        """The uint8 image of ``row``."""
        camera = self.camera
        anchor = tuple(float(row[i]) if i is not None else None for _, i in self.anchor)
        if anchor != self.placed and None not in anchor:  # the decoys around the anchor
            for (name, _), value in zip(self.anchor, anchor):
                camera.set(name, value)
            camera.place_decoys()
            self.placed = anchor
        for name, i in self.pose:
            camera.set(name, float(row[i]))
        return camera.image(int(row[self.frame]))

    def jpeg(self, row: np.ndarray) -> bytes:
        from PIL import Image

        buffer = io.BytesIO()
        Image.fromarray(self.image(row)).save(buffer, format="JPEG", quality=QUALITY)
        return buffer.getvalue()
