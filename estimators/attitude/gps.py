"""Whether the GPS velocity may aid the attitude estimate: told, stale, implausible or
inconsistent samples are refused (plain floats, one call per step).

A GPS receiver that is jammed, spoofed or stuck does not always say so; the monitor judges
the stream itself and the estimator's own velocity:

* **told**: the ``valid`` input false refuses every sample;
* **stale**: a velocity unchanged to the bit for longer than ``timeout`` (a frozen receiver;
  a receiver at its own rate repeats a value only for its sample interval, shorter);
* **implausible**: a new velocity farther from the previous new one than
  ``gate + max_accel dt`` (dt between the two): no airframe accelerates so (garbage);
* **inconsistent**: farther than ``gate`` from the estimator's velocity ``v_hat``.

A sample that passes all four is accepted. The GPS is **in use** while a sample was accepted
within the last ``timeout``; once out of use, it comes back when the stream has been
plausible and fresh for ``timeout``, and the estimator then restarts its velocity from the
GPS (``reset``), since its own has dead-reckoned meanwhile.
"""

from __future__ import annotations

import math


class GpsMonitor:
    """The GPS judge of the module docstring.

    Parameters
    ----------
    gate : float
        Largest accepted distance (m/s) of a sample from the estimator's velocity, and the
        allowance of the plausibility test.
    max_accel : float
        Largest plausible acceleration (m/s^2) between two new samples.
    timeout : float
        Seconds without an accepted sample before the GPS is out of use, of a stuck value
        before it is stale, and of a plausible stream before it is back in use.
    """

    def __init__(self, gate: float, max_accel: float, timeout: float):
        for name, value in (("gate", gate), ("max_accel", max_accel), ("timeout", timeout)):
            if not (value > 0.0 and math.isfinite(value)):
                raise ValueError(f"{name} = {value}: expected a finite number > 0")
        self.gate, self.max_accel, self.timeout = gate, max_accel, timeout
        self.in_use = False
        self._last = None  # the last new sample (vx, vy, vz) and when it came
        self._last_time = -math.inf
        self._accepted_time = -math.inf
        self._plausible_since = math.inf

    def update(self, now: float, v, valid: bool, v_hat) -> tuple[bool, bool]:
        """Judge the sample ``v`` (three floats) at time ``now``: ``(accept, reset)``, the
        sample to be used now, and the estimator to restart its velocity from it first."""
        if v != self._last:  # a new sample: plausible after the previous new one?
            if self._last is not None and _distance(v, self._last) > (
                self.gate + self.max_accel * (now - self._last_time)
            ):
                self._plausible_since = math.inf
            elif self._plausible_since == math.inf:
                self._plausible_since = now
            self._last, self._last_time = v, now
        if not valid or now - self._last_time > self.timeout:  # told, or stale
            self._plausible_since = math.inf
        reset = False
        if self._plausible_since > now:
            accept = False
        elif self.in_use:
            accept = _distance(v, v_hat) <= self.gate
        elif self._accepted_time == -math.inf or now - self._plausible_since >= self.timeout:
            accept = reset = True  # the first, or back after a plausible stream of timeout
        else:
            accept = False
        if accept:
            self._accepted_time = now
        self.in_use = now - self._accepted_time <= self.timeout
        return accept, reset


def _distance(a, b) -> float:
    dx, dy, dz = a[0] - b[0], a[1] - b[1], a[2] - b[2]
    return math.sqrt(dx * dx + dy * dy + dz * dz)
