"""A short history of a model's inputs, to read them as they were at an earlier time: the
VisionEstimator's attitude and altimeter at the exposure time of an image that reaches it
``latency`` seconds later (docs/vision.md, "Timing").

Each step appends ``(t_start, t_end, values)``. :meth:`InputHistory.at` returns the sample
of the step in which time ``te`` fell: the first step with ``t_end >= te`` (the Camera
images the pose of the end of the step in which the exposure time falls, so the attitude of
that same step end goes with it). With ``te`` in the current step (no latency) that is the
current sample: the inputs as they are, bit for bit. Older than the history: the oldest
sample (``stale`` counts how often; the history is sized by a parameter).

Cost: a tuple and a deque append per step; the look-up walks back over the latency's steps
once per image.
"""

from __future__ import annotations

from collections import deque

#: tolerance of the time comparisons [s]
EPS = 1e-9


class InputHistory:
    """The samples of the last ``length`` seconds (at least one)."""

    def __init__(self, length: float):
        self.length = length
        self._samples: deque = deque()
        self.stale = 0

    def append(self, t_start: float, t_end: float, values: tuple) -> None:
        samples = self._samples
        samples.append((t_start, t_end, values))
        while len(samples) > 1 and samples[0][1] < t_end - self.length - EPS:
            samples.popleft()

    def at(self, te: float) -> tuple[float, tuple]:
        """``(t_start, values)`` of the step in which ``te`` fell (module docstring)."""
        samples = self._samples
        found = samples[-1]
        for sample in reversed(samples):
            if sample[1] < te - EPS:
                break
            found = sample
        else:
            if found[1] > te + EPS and found[0] > te + EPS:  # older than the history
                self.stale += 1
        return found[0], found[2]
