"""Objects on the ground that are not the target (numpy only): :class:`Decoy`, the seeded
decoy rule :func:`place_decoys`, target-like clutter :func:`place_clutter` and decoys
identical in outline to the target on its path :func:`place_twins` (docs/rendering.md
"Decoys and clutter").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..geometry import TARGET_HALF_SIDE
from .projection import VERTEX_SIGNS

#: Largest number of decoys and clutter objects of a scene (each costs a coverage pass over
#: its bounding box): checked where a scene is made from parameters.
MAX_OBJECTS = 64


@dataclass(frozen=True)
class Decoy:
    """An object on the ground that is not the target.

    ``kind`` is ``"rect"`` (half sides ``half_x``, ``half_y`` along its axes, rotated by
    ``psi`` about z), ``"disc"`` (radius ``half_x``) or ``"ellipse"`` (half axes ``half_x``
    along ``psi`` and ``half_y`` across); centre ``(x, y)`` on z = 0; grey
    ``ground_mean + contrast``. ``code >= 0``: a square drawn as the coded target with that
    code of :data:`estimators.imaging.fiducial.FAMILY` (``half_x`` its half side).
    """

    kind: str
    x: float
    y: float
    psi: float = 0.0
    half_x: float = TARGET_HALF_SIDE  # [m] by default, the target's size
    half_y: float = TARGET_HALF_SIDE
    contrast: float = -70.0
    code: int = -1

    def vertices(self) -> np.ndarray:
        """Ground corners (4, 2) of a ``rect``, in the target's vertex order."""
        c, s = math.cos(self.psi), math.sin(self.psi)
        return np.array(
            [(self.x + self.half_x * sx * c - self.half_y * sy * s,
              self.y + self.half_x * sx * s + self.half_y * sy * c) for sx, sy in VERTEX_SIGNS]
        )  # fmt: skip


def _draw_centre(rng, centre, ring, keep, out, clearance):
    """A centre at a random angle and a distance in ``ring`` from ``centre``, redrawn (up to
    50 times) while it is closer than ``clearance`` to a point of ``keep`` or another object."""
    for _ in range(50):
        a = rng.uniform(0.0, 2.0 * math.pi)
        r = rng.uniform(*ring)
        x, y = centre[0] + r * math.cos(a), centre[1] + r * math.sin(a)
        near = [(p[0], p[1]) for p in keep] + [(d.x, d.y) for d in out]
        if all(math.hypot(x - px, y - py) >= clearance for px, py in near):
            break
    return x, y


def place_decoys(
    seed: int,
    centre=(0.0, 0.0),
    count: int = 4,
    ring=(1.2, 3.0),
    keep_out=(),
    clearance: float = 0.9,
    half_size: float = TARGET_HALF_SIDE,
    contrast: float = -70.0,
) -> tuple[Decoy, ...]:
    """Decoys around ``centre``, by a seeded rule: kinds in turn ``rect`` (aspect 2 to 3),
    large square (1.8 to 2.5 target sides), disc (radius 0.9 to 1.2 half sides), small square
    (0.4 to 0.55 sides); random heading; centre at a random angle and a distance in ``ring``
    [m] from ``centre``, redrawn (up to 50 times) while it is closer than ``clearance`` [m] to
    a point of ``keep_out`` (e.g. samples of the target's path) or to another decoy.
    """
    rng = np.random.default_rng([int(seed), 4])
    keep = [tuple(p) for p in keep_out]
    out: list[Decoy] = []
    for k in range(count):
        kind = k % 4
        x, y = _draw_centre(rng, centre, ring, keep, out, clearance)
        psi = rng.uniform(0.0, math.pi)
        if kind == 0:
            hx = half_size * rng.uniform(1.4, 1.8)
            hy = hx / rng.uniform(2.0, 3.0)
            out.append(Decoy("rect", x, y, psi, hx, hy, contrast))
        elif kind == 1:
            h = half_size * rng.uniform(1.8, 2.5)
            out.append(Decoy("rect", x, y, psi, h, h, contrast))
        elif kind == 2:
            out.append(Decoy("disc", x, y, 0.0, half_size * rng.uniform(0.9, 1.2), 0.0, contrast))
        else:
            h = half_size * rng.uniform(0.4, 0.55)
            out.append(Decoy("rect", x, y, psi, h, h, contrast))
    return tuple(out)


def place_clutter(
    seed: int,
    centre=(0.0, 0.0),
    count: int = 15,
    radius: float = 6.0,
    half_size: float = TARGET_HALF_SIDE,
    contrast=(-90.0, -40.0),
    keep_out=(),
    clearance: float = 0.0,
) -> tuple[Decoy, ...]:
    """Target-like dark blobs: ``count`` objects of about the target's size and darkness
    scattered uniformly over the disc of ``radius`` [m] about ``centre``, kinds in turn: a
    disc (radius 0.9 to 1.3 half sides), an ellipse (half axes 1.0 to 1.5 and 0.6 to 0.9 half
    sides), a rectangle of aspect 1.3 to 1.8 (long half side 1.1 to 1.5 half sides), a
    square of 1.5 to 1.9 target sides (the target's shape at the wrong size); contrast
    uniform in ``contrast``; at least ``clearance`` [m] from ``keep_out`` points and from
    each other (up to 50 draws)."""
    rng = np.random.default_rng([int(seed), 5])
    keep = [tuple(p) for p in keep_out]
    out: list[Decoy] = []
    s = half_size
    for k in range(count):
        x, y = _draw_centre(rng, centre, (0.0, radius), keep, out, clearance)
        psi, grey = rng.uniform(0.0, math.pi), rng.uniform(*contrast)
        kind = k % 4
        if kind == 0:
            out.append(Decoy("disc", x, y, 0.0, s * rng.uniform(0.9, 1.3), 0.0, grey))
        elif kind == 1:
            hx, hy = s * rng.uniform(1.0, 1.5), s * rng.uniform(0.6, 0.9)
            out.append(Decoy("ellipse", x, y, psi, hx, hy, grey))
        elif kind == 2:
            hx = s * rng.uniform(1.1, 1.5)
            out.append(Decoy("rect", x, y, psi, hx, hx / rng.uniform(1.3, 1.8), grey))
        else:
            h = s * rng.uniform(1.5, 1.9)
            out.append(Decoy("rect", x, y, psi, h, h, grey))
    return tuple(out)


def place_twins(path, count: int, half_size: float = TARGET_HALF_SIDE, contrast: float = -70.0,
                codes=(), seed: int = 0) -> tuple[Decoy, ...]:  # fmt: skip
    """``count`` squares identical in outline to the target (half side ``half_size``, the
    same contrast) centred on points of the target's ``path`` (a sequence of ``(x, y)``),
    evenly spaced along it, random heading; decoy ``k`` carries code ``codes[k]`` when given
    (another code of the family: identical outline, another identity), else it is plain."""
    rng = np.random.default_rng([int(seed), 6])
    path = [tuple(p) for p in path]
    out = []
    for k in range(count):
        x, y = path[int((k + 0.5) * len(path) / count)]
        code = int(codes[k]) if k < len(codes) else -1
        psi = rng.uniform(0.0, math.pi)
        out.append(Decoy("rect", x, y, psi, half_size, half_size, contrast, code))
    return tuple(out)
