"""What the page shows of a mission beyond the recorded columns: the true errors beside the
estimated ones, and which columns play which part (the top view, the camera, the phase).

:class:`MissionView` is made from a run's column names and its ``mission:`` spec (from the
live feed's hello or a finished run's ``run.json``); it is None for a run without a mission
or whose recording lacks what the page draws (a foreign config: the page shows the
variables the user picks). :meth:`MissionView.extend` appends the truths of the estimator's
errors (:func:`quadtrack.mission.truths.vision_truths`, the optical centre's) and the true
horizontal error (the lock's) to a block of rows; the rate truths are differentiated over
the block with the last rows of the block before it, so blocks of any size give the series
of the whole run but at their seams.
"""

from __future__ import annotations

import numpy as np

from fmus.guidance import PHASE_NAMES

from ..mission.spec import MissionSpec
from ..mission.truths import vision_truths

#: The estimates compared with their truths on the page.
ERRORS = ("ex", "ey", "ez", "dex", "dey", "dez")
#: Columns the page draws, by role: what a run must record to get the mission's panels.
DRAWN = {
    "uav": ("x", "y", "z", "phi", "theta", "psi", "vx", "vy", "vz"),
    "target": ("xt", "yt", "vxt", "vyt"),
    "camera": ("x_cca", "y_cca", "r_cca", "visible", "frame"),
    "vision": ERRORS + ("z_d", "valid"),
    "guidance": ("phase",),
}
#: Columns the page draws when they are recorded: the detector's verdict, and the guidance's
#: reference (the search circle it flew: its largest distance from the search centre).
OPTIONAL = {"camera": ("detected",), "guidance": ("x_ref", "y_ref")}
#: The page's colours of the phases (those of the figures, quadtrack.mission.figures).
PHASE_COLOURS = {0: "#1f77b4", 1: "#ff7f0e", 2: "#2ca02c", 3: "#d62728"}
#: Rows of the previous block kept to differentiate across the seam.
CONTEXT = 3


class MissionView:
    """The mission's part of the page for the columns ``names`` (see the module docstring)."""

    def __init__(self, names: list[str], spec: MissionSpec):
        self.names = list(names)
        self.spec = spec
        self.derived = [f"truth.{n}" for n in ERRORS] + ["truth.horizontal"]
        self.dtype = [(n, np.float64) for n in self.names]
        self.context = None

    @classmethod
    def of(cls, names: list[str], spec: dict | None) -> MissionView | None:
        """The view of a run with a ``mission:`` section whose recording has what the page
        draws, else None."""
        if spec is None:
            return None
        mission = MissionSpec.from_dict(spec)
        needed = [mission.column(role, n) for role, columns in DRAWN.items() for n in columns]
        if any(n not in names for n in needed):
            return None
        return cls(names, mission)

    def extend(self, block: np.ndarray) -> np.ndarray:
        """``block`` with the derived columns appended (the truths, the horizontal error)."""
        block = np.asarray(block, dtype=np.float64)
        joined = block if self.context is None else np.vstack([self.context, block])
        self.context = joined[-CONTEXT:]
        start = len(joined) - len(block)
        result = np.rec.fromarrays(joined.T, dtype=self.dtype)
        truths = vision_truths(result, self.spec)
        col = self.spec.column
        horizontal = np.hypot(result[col("uav", "x")] - result[col("target", "xt")],
                              result[col("uav", "y")] - result[col("target", "yt")])  # fmt: skip
        extra = np.column_stack([truths[n] for n in ERRORS] + [horizontal])
        return np.hstack([block, extra[start:]])

    def page(self, camera: dict) -> dict:
        """What the page reads to draw the mission: the columns by part, the phases, the
        lock radius, the search centre and the camera's image size and kind."""
        col = self.spec.column
        part = {f"{role}.{n}": col(role, n) for role, columns in DRAWN.items() for n in columns}
        for name in (f"u{i}" for i in range(1, 5)):
            part[f"camera.{name}"] = col("camera", name)
        for name in (f"n{i}" for i in range(1, 5)):
            part[f"camera.{name}"] = col("camera", name)
        for role, columns in OPTIONAL.items():
            for name in columns:
                if col(role, name) in self.names:
                    part[f"{role}.{name}"] = col(role, name)
        return {
            "columns": part,
            "phases": {str(k): v for k, v in PHASE_NAMES.items()},
            "phase_colours": {str(k): v for k, v in PHASE_COLOURS.items()},
            "lock_radius": self.spec.lock_radius,
            "search_centre": list(self.spec.search_centre),
            "camera": camera,
            "errors": list(ERRORS),
        }
