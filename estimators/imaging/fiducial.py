"""The coded target: a 3 x 3 binary code inside the dark square's one-cell border, its family
and its reading (numpy only; docs/rendering.md "The coded target").

Layout: the square of side ``2 s`` is a grid of ``GRID`` x ``GRID`` = 5 x 5 cells of side
``2 s / 5``; the outer ring of 16 cells is dark (the square's outline is the plain target's),
the inner 3 x 3 cells carry the bits, 1 = light. Cell ``(r, c)`` (row along the target's y,
column along its x, both 0..4) has its centre at target-frame coordinates
``(-s + (c + 1/2) 2s/5, -s + (r + 1/2) 2s/5)``; bit ``3 (r - 1) + (c - 1)`` is the inner cell
``(r, c)``. Turning the target by 90 deg turns the grid: :func:`rotate` is that permutation.

The family (:data:`FAMILY`, like ArUco's dictionaries but for 9 bits): codes taken greedily in
increasing order, each kept when its Hamming distance to its own three other rotations and to
every rotation of the codes already kept is at least ``MIN_DISTANCE`` = 3, and it has at least
two light and two dark bits (a plain dark square reads as code 0). A reading at distance 0 or 1
from one rotation of a code is that code (one wrong bit is corrected); anything else is
"another object".
"""

from __future__ import annotations

import numpy as np

#: Cells per side of the coded square (one border cell each side, three code cells).
GRID = 5
#: Smallest Hamming distance between any two rotations of the family's codes.
MIN_DISTANCE = 3
#: Largest Hamming distance of a reading still taken as the code.
MAX_CORRECTED = 1


def _bits(code: int) -> np.ndarray:
    return np.array([(code >> k) & 1 for k in range(9)], dtype=np.int8).reshape(3, 3)


def _code(bits: np.ndarray) -> int:
    return int(sum(int(b) << k for k, b in enumerate(np.asarray(bits).ravel())))


def rotate(code: int, quarter_turns: int = 1) -> int:
    """The code read on the grid turned by ``quarter_turns`` x 90 deg (counter-clockwise in
    the target frame: x toward y)."""
    # a turn by +90 deg maps target-frame (x, y) to (-y, x): cell (r, c) moves to (c, 2 - r)
    return _code(np.rot90(_bits(code), -int(quarter_turns) % 4))


def hamming(a: int, b: int) -> int:
    return bin((a ^ b) & 0x1FF).count("1")


def _family() -> tuple[int, ...]:
    kept: list[int] = []
    for code in range(512):
        light = bin(code).count("1")
        if light < 2 or light > 7:
            continue
        if min(hamming(code, rotate(code, k)) for k in (1, 2, 3)) < MIN_DISTANCE:
            continue
        if all(hamming(code, rotate(other, k)) >= MIN_DISTANCE
               for other in kept for k in range(4)):  # fmt: skip
            kept.append(code)
    return tuple(kept)


#: The codes (index = the target's ``code_id``).
FAMILY = _family()


def cell_centres(half_size: float) -> np.ndarray:
    """Target-frame centres (9, 2) of the code cells, bit order."""
    step = 2.0 * half_size / GRID
    return np.array(
        [(-half_size + (c + 0.5) * step, -half_size + (r + 0.5) * step)
         for r in range(1, 4) for c in range(1, 4)]
    )  # fmt: skip


def light_cells(code_id: int, half_size: float) -> list[np.ndarray]:
    """Target-frame corner lists (4, 2) of the light cells of code ``FAMILY[code_id]``."""
    bits = FAMILY[code_id]
    half_cell = half_size / GRID
    return [
        np.array([(x + sx * half_cell, y + sy * half_cell)
                  for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))])
        for k, (x, y) in enumerate(cell_centres(half_size)) if (bits >> k) & 1
    ]  # fmt: skip


def ring_centres(half_size: float) -> np.ndarray:
    """Target-frame centres (16, 2) of the dark border cells."""
    step = 2.0 * half_size / GRID
    return np.array(
        [(-half_size + (c + 0.5) * step, -half_size + (r + 0.5) * step)
         for r in range(GRID) for c in range(GRID) if r in (0, GRID - 1) or c in (0, GRID - 1)]
    )  # fmt: skip


def identify(reading: int) -> tuple[int, int, int]:
    """``(code_id, quarter_turns, distance)`` of the family's code closest to ``reading``
    under the four rotations (``quarter_turns``: the reading is ``rotate(FAMILY[id], k)``);
    ``code_id = -1`` when no code is within MAX_CORRECTED."""
    best = (-1, 0, 10)
    for index, code in enumerate(FAMILY):
        for k in range(4):
            d = hamming(reading, rotate(code, k))
            if d < best[2]:
                best = (index, k, d)
    return best if best[2] <= MAX_CORRECTED else (-1, best[1], best[2])
