"""Parameter tables as frozen dataclasses, and the pinhole intrinsics table.

A parameter table is a frozen dataclass whose every field is made by :func:`parameter`: the
field's name, default, description and unit are stated once, there. Pure code (the
``estimators``) takes an instance; an FMU generates its FMI parameters from the class with
:func:`fmus.model.parameter_vars` (same names, defaults, units and descriptions; the FMI type
is the default's type: float, int or bool).

This is a leaf module: it imports only :mod:`dataclasses`, so ``estimators`` may import it
without an import cycle and without importing anything of the FMI side.
"""

from __future__ import annotations

from dataclasses import dataclass, field


def parameter(default, description: str, unit: str = "", low=None, high=None):
    """A dataclass field with its FMI description, unit and bounds (``low``, ``high``: the
    FMI ``min`` and ``max``, None for none; FMI type: that of ``default``)."""
    return field(default=default, metadata={"description": description, "unit": unit,
                                            "low": low, "high": high})  # fmt: skip


#: Largest image side [px]: the rendered image's passes hold a few arrays of its size.
MAX_IMAGE_SIDE = 4096


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics (eq 33), the Camera's and the VisionEstimator's parameters.

    ``fu = kx f`` and ``fn = ky f`` are the focal lengths in pixels; ``u`` is bounded by
    ``width`` and ``n`` by ``height``.
    """

    f: float = parameter(0.004, "focal length", "m")
    kx: float = parameter(125000.0, "pixels per metre along u (x_cam)", "px/m")
    ky: float = parameter(125000.0, "pixels per metre along n (y_cam)", "px/m")
    u0: float = parameter(320.0, "principal point u", "px")
    n0: float = parameter(240.0, "principal point n", "px")
    width: int = parameter(640, "image width [px]: the range of u (along x_cam)", "", 1,
                           MAX_IMAGE_SIDE)  # fmt: skip
    height: int = parameter(480, "image height [px]: the range of n (along y_cam)", "", 1,
                            MAX_IMAGE_SIDE)  # fmt: skip

    @property
    def fu(self) -> float:
        return self.kx * self.f

    @property
    def fn(self) -> float:
        return self.ky * self.f


@dataclass(frozen=True)
class LensDistortion:
    """Brown-Conrady lens distortion (OpenCV's ``k1, k2, p1, p2, k3``), on normalised image
    coordinates ``x = (u - u0) / fu``, ``y = (n - n0) / fn``, ``r^2 = x^2 + y^2``:

        x_d = x (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x y + p2 (r^2 + 2 x^2)
        y_d = y (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y^2) + 2 p2 x y

    All zero (the default): the ideal pinhole of eq 32-33. ``estimators.imaging.lens``
    applies and inverts it; docs/rendering.md "Lens distortion" gives the typical values.
    """

    k1: float = parameter(0.0, "radial distortion coefficient of r^2 (< 0: barrel)", "1")
    k2: float = parameter(0.0, "radial distortion coefficient of r^4", "1")
    p1: float = parameter(0.0, "tangential (decentring) distortion coefficient p1", "1")
    p2: float = parameter(0.0, "tangential (decentring) distortion coefficient p2", "1")
    k3: float = parameter(0.0, "radial distortion coefficient of r^6", "1")

    @property
    def is_zero(self) -> bool:
        return self.k1 == self.k2 == self.p1 == self.p2 == self.k3 == 0.0
