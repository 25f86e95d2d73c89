"""The Camera's exposure-plus-processing latency: the outputs of the image exposed at ``t_k``
appear at ``t_k + latency`` (docs/camera_and_target.md, "Timing").

A real camera integrates its image over an exposure, reads it out, and the detector needs its
time: a small drone camera at 30 frames/s with on-board detection has 30-80 ms from the middle
of the exposure to the features (a rolling shutter reads 640 x 480 in about a frame period;
the detection takes 10-20 ms more). The Camera computes each image at its exposure time, from
the pose of that moment, and this queue holds the image's outputs until they are due:

    release time of image k = t0 + k / frame_rate + latency

(the first step end at or after it: with 1 ms steps the outputs appear up to 1 ms later).
Several images can be on their way at once (a latency longer than a frame period). With
``latency = 0`` nothing is queued: the outputs change in the step the image is taken, bit for
bit the Camera without latency.

Cost: one tuple of the image's outputs per frame and a comparison per step.
"""

from __future__ import annotations

from collections import deque

#: tolerance of the release time comparison [s]: times are sums of a start and k / rate
EPS = 1e-9


class FrameDelay:
    """The queue of images taken and not yet output. ``push`` one image's exposure time and
    outputs; ``due(now)`` returns ``(exposure_time, outputs)`` of the latest image whose
    release time has come (the ones before it, if several came due in one step, are
    superseded), or None."""

    def __init__(self, latency: float):
        self.latency = latency
        self._queue: deque = deque()

    def push(self, exposure_time: float, outputs: tuple) -> None:
        self._queue.append((exposure_time, outputs))

    def due(self, now: float):
        out = None
        queue, latency = self._queue, self.latency
        while queue and queue[0][0] + latency <= now + EPS:
            out = queue.popleft()
        return out

    def __len__(self) -> int:
        return len(self._queue)
