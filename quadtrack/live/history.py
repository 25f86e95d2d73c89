"""The rows a live view keeps: a bounded store that thins itself, so an endless run's view
holds the whole run in the memory of :data:`CAPACITY` rows.

:class:`History` appends blocks of float64 rows (``time`` first); full, it keeps every other
row of what it holds (the older rows get coarser, the newest block stays whole), so its
memory is flat and its rows still span the run from its start. :meth:`History.snapshot` is
what a browser gets when it connects: at most ``rows`` rows spread over the whole run, the
last one included.
"""

from __future__ import annotations

import numpy as np

#: Rows a history holds at most.
CAPACITY = 20_000


class History:
    """Rows of ``columns`` float64 values, at most ``capacity`` of them."""

    def __init__(self, columns: int, capacity: int = CAPACITY):
        self.data = np.zeros((capacity, columns))
        self.count = 0
        self.thinned = 0  # how often the store kept every other row

    @property
    def rows(self) -> np.ndarray:
        """The rows held (a view)."""
        return self.data[: self.count]

    def append(self, block: np.ndarray) -> None:
        block = np.asarray(block, dtype=np.float64)
        capacity = len(self.data)
        if len(block) >= capacity:  # larger than the store: its own rows, thinned to fit
            block = block[:: -(-len(block) // (capacity // 2))]
        while self.count + len(block) > capacity:
            kept = self.data[0 : self.count : 2]
            self.data[: len(kept)] = kept
            self.count = len(kept)
            self.thinned += 1
        self.data[self.count : self.count + len(block)] = block
        self.count += len(block)

    def snapshot(self, rows: int = 2000) -> np.ndarray:
        """At most ``rows`` rows evenly spread over the rows held, the last one included."""
        held = self.rows
        if len(held) <= rows:
            return held.copy()
        stride = -(-len(held) // (rows - 1))
        picked = held[::stride]
        if picked[-1, 0] != held[-1, 0]:
            picked = np.vstack([picked, held[-1:]])
        return picked

    def at(self, time: float) -> np.ndarray | None:
        """The row held nearest ``time`` at or before it (the first row before the start),
        or None when empty."""
        if not self.count:
            return None
        index = int(np.searchsorted(self.data[: self.count, 0], time, side="right")) - 1
        return self.data[max(0, index)]
