"""What the MissionGuidance knows of the camera's coverage (section 4.2): the half-footprint
of its no-descent rule in track and the radius of its search circle.

``footprint_source`` 0 takes them from the Camera's ``r_cca`` and ``r_cca_level`` inputs
(the Camera's geometry of its true pose: what the paper's wiring does); 1 computes them as a
real UAV can, from the camera's intrinsics (the guidance's ``f kx ky u0 n0 width height``,
bound to the Camera's and the VisionEstimator's through system parameters: the calibrated
ones in configs/parts/realistic.yaml), its mount (``cam_x cam_y cam_z``), the estimated
attitude (the guidance's ``phi theta psi``) and the altimeter's height
(:func:`estimators.vision.footprint.inscribed_radius`, the Camera's geometry):

* no descent while the target is off centre by more than ``centre_fraction`` of the
  half-footprint ``r_cca(phi_hat, theta_hat, psi_hat, h_hat)`` (in track, ``h_hat`` the
  altitude filter's height); computed once per visual estimate (its ``vis_frame``: about
  30 us, 1 ms per simulated second), held in between;
* the search circle's radius the level footprint's ``r_cca(0, 0, psi_hat, z)`` at the height
  ``z`` when the climb ends (the hover coverage; the Camera's ``r_cca_level``).

With source 0 and the input not positive (unconnected) the computed value is used as well.
"""

from __future__ import annotations

from estimators.geometry import CAMERA_MOUNT
from estimators.parameters import CameraIntrinsics
from estimators.vision.footprint import FLIP, inscribed_radius

from ..model import PARAMETER, Var, parameter_vars, require, table_values

PARAMETERS = (
    Var("footprint_source", PARAMETER, 1,
        "the footprint: 0 the Camera's r_cca and r_cca_level inputs (its true pose), 1 from "
        "the camera's intrinsics, the estimated attitude and the altimeter", type=int),
    *parameter_vars(CameraIntrinsics),  # the camera's, as the estimating side knows them
    Var("cam_x", PARAMETER, CAMERA_MOUNT[0], "camera offset x in the body frame", "m"),
    Var("cam_y", PARAMETER, CAMERA_MOUNT[1], "camera offset y in the body frame", "m"),
    Var("cam_z", PARAMETER, CAMERA_MOUNT[2], "camera offset z in the body frame", "m"),
)  # fmt: skip


class Coverage:
    """The half-footprint and the search radius of the module docstring."""

    def __init__(self, model):
        require(model.footprint_source in (0, 1), "footprint_source", "0 or 1",
                model.footprint_source)  # fmt: skip
        for name in ("f", "kx", "ky", "width", "height"):
            value = getattr(model, name)
            require(value > 0, name, "a number > 0", value)
        self.model = model
        self.cam = table_values(CameraIntrinsics, model)
        self.mount = (model.cam_x, model.cam_y, model.cam_z, FLIP)
        self._key = None
        self._half = 0.0

    def half_footprint(self, height: float, key) -> float:
        """The half-footprint at the estimated attitude and ``height``, recomputed when
        ``key`` (the visual estimate's frame) changes."""
        m = self.model
        if m.footprint_source == 0 and m.r_cca > 0.0:
            return m.r_cca
        if key != self._key:
            self._key = key
            self._half = inscribed_radius(m.phi, m.theta, m.psi, height, self.mount, self.cam)
        return self._half

    def search_radius(self) -> float:
        """The search circle's radius when the climb ends: the level footprint's (source 0:
        the Camera's ``r_cca_level``, else its ``r_cca``), ``r_search`` if none is known."""
        m = self.model
        if m.footprint_source == 0:
            for radius in (m.r_cca_level, m.r_cca):
                if radius > 0.0:
                    return radius
        radius = inscribed_radius(0.0, 0.0, m.psi, m.z, self.mount, self.cam)
        return radius if radius > 0.0 else m.r_search
