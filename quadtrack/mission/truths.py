"""The true values of what the VisionEstimator estimates, from a recorded result.

The estimator's errors refer to the camera's optical centre (docs/vision.md), not to the
centre of mass: the camera sits at the body-frame offset ``m = (cam_x, cam_y, cam_z)``
(5 cm below the centre of mass by default), so the optical centre is

    O_c = p + R(phi, theta, psi) m                       (R = Rz(psi) Ry(theta) Rx(phi))

which moves horizontally by ``|m| sin(tilt)`` against the centre of mass: 1.7 cm at 20 deg
of tilt. Comparing the estimates with centre-of-mass truths would count that lever arm as
estimation error; the truths here are the optical centre's::

    ex = xt - O_cx,   ey = yt - O_cy,   z_rel = O_cz - zt,   ez = z_d - z_rel
    dex = vxt - O_cx',   dey = vyt - O_cy',   dez = -z_rel' = -(O_cz' - vzt)

with ``O_c'`` the time derivative of the recorded ``O_c`` (second-order central differences,
:func:`numpy.gradient`, on the recording's time grid: the rotation rates are not recorded).
A target without ``zt`` / ``vzt`` columns is on the ground (0). When the VisionEstimator
refers its errors to the centre of mass (``com_reference``), so do the truths (m = 0).
"""

from __future__ import annotations

import numpy as np

from estimators.geometry import apply, rotation_of

from .spec import MissionSpec


def _column(result, spec: MissionSpec, role: str, name: str, default=None):
    column = spec.column(role, name)
    if column not in (result.dtype.names or ()):
        return default
    return np.asarray(result[column], dtype=float)


def optical_centre(result, spec: MissionSpec) -> np.ndarray:
    """``O_c = p + R m`` per recorded sample: an array of shape (n, 3); the centre of mass
    ``p`` when the estimates refer to it (``spec.estimates_at_com``)."""
    col = lambda name: _column(result, spec, "uav", name)  # noqa: E731
    phi, theta, psi = col("phi"), col("theta"), col("psi")
    # R per sample (estimators.geometry.rotation_of takes numpy arrays elementwise)
    r = rotation_of(np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi),
                    np.sin(psi))  # fmt: skip
    mount = (0.0, 0.0, 0.0) if spec.estimates_at_com else spec.camera_mount
    position = np.column_stack([col("x"), col("y"), col("z")])
    return position + np.column_stack(apply(r, mount))  # O_c = p + R m


def vision_truths(result, spec: MissionSpec | None = None) -> dict[str, np.ndarray]:
    """The truths of the VisionEstimator's ``ex ey ez dex dey dez z_rel`` (module docstring),
    one array per name over the recorded samples."""
    spec = spec or MissionSpec()
    t = np.asarray(result["time"], dtype=float)
    centre = optical_centre(result, spec)
    if t.size > 2:
        velocity = np.gradient(centre, t, axis=0, edge_order=2)
    else:  # too short to differentiate: the centre of mass's velocity
        velocity = np.column_stack([_column(result, spec, "uav", n) for n in ("vx", "vy", "vz")])
    zeros = np.zeros_like(t)
    zt = _column(result, spec, "target", "zt", zeros)
    vzt = _column(result, spec, "target", "vzt", zeros)
    z_rel = centre[:, 2] - zt
    return {
        "ex": _column(result, spec, "target", "xt") - centre[:, 0],
        "ey": _column(result, spec, "target", "yt") - centre[:, 1],
        "ez": _column(result, spec, "vision", "z_d") - z_rel,
        "dex": _column(result, spec, "target", "vxt") - velocity[:, 0],
        "dey": _column(result, spec, "target", "vyt") - velocity[:, 1],
        "dez": -(velocity[:, 2] - vzt),
        "z_rel": z_rel,
    }
