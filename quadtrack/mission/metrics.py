"""Mission metrics from a recorded result (a structured array with ``component.variable``).

The components of the roles and the settings come from the run's
:class:`~quadtrack.mission.spec.MissionSpec` (the config's ``mission:`` section). Definitions:

- ``t_first_detection``: first time the target centre is in the camera coverage area
  (``camera.in_cca``); ``t_track``: first time the guidance is in its track phase.
- ``t_lock``: first time after ``t_track`` with the true horizontal error (UAV centre of mass
  over target centre) below ``lock_radius``; ``time_to_lock = t_lock - t_track``.
- Tracking errors after lock and after ``settle`` seconds of tracking: RMS and maximum of
  ``sqrt((x - xt)^2 + (y - yt)^2)`` (truth) over every sample from ``t_lock`` (from
  ``t_track + settle``) to the end of the run, whatever the phase: the time lost (and searching
  again) counts with its error.
- Visual estimate minus truth while the estimator is valid in track, the truth taken at the
  time the image was taken (``camera.frame / frame_rate``, interpolated in the recording), so
  that the one-frame hold of a 30 frames/s camera is not counted as estimation error, and at
  the camera's optical centre, to which the estimates refer (:mod:`.truths`: ``ex`` against
  ``xt - O_cx``, ``dex`` against ``vxt - O_cx'``, ``ez`` against ``z_d - z_rel_true`` with
  ``z_rel_true`` the optical centre's height above the target, ``dez`` against
  ``-z_rel_true'``, and so on).
- ``altitude_error_rms``: ``z_rel_true - z_d`` (the camera's height) after ``settle`` s of tracking.
- ``in_view_share``: share of the samples from ``t_lock`` to the end with all four vertices in
  the image (``in_view_share_settled``: from ``in_view_settle`` seconds of tracking on, 10 s
  by default), whatever the phase.
- ``lost_time``: time from ``t_lock`` to the end with the target lost: out of view, or the
  guidance not tracking (lost, or searching again); each sample counts until the next one.
  ``losses``: the number of such episodes; ``longest_loss``: the longest [s].
  (docs/metrics.md)
- ``control_effort``: integral of ``sum w_i^2`` over the run [rad^2/s].
- ``chattering_roll``, ``_pitch``, ``_yaw``: total variation of U2, U3, U4 from ``t_track``
  to the end, per second [N m/s], at the controller's own step (its ``U?_total_variation``
  outputs); ``chattering_index``: their sum.
"""

from __future__ import annotations

import math

import numpy as np

from fmus.guidance import TRACK as TRACK_PHASE  # noqa: E402

from .spec import MissionSpec  # noqa: E402
from .truths import vision_truths  # noqa: E402

#: The axes of the chattering metrics, in the order of the torques U2, U3, U4.
CHATTERING_AXES = ("roll", "pitch", "yaw")
#: The visual estimates compared with the truth (``vision_<name>_error_rms``).
VISION_ESTIMATES = ("ex", "ey", "ez", "dex", "dey", "dez", "z_rel")
#: Every metric :func:`mission_metrics` returns, by name (a campaign's ``success:`` names
#: some of them; tests/test_mission.py checks the two agree).
METRICS = (
    "t_first_detection", "t_track", "t_lock", "time_to_lock",
    "horizontal_error_rms_after_lock", "horizontal_error_max_after_lock",
    "horizontal_error_rms_settled", "horizontal_error_max_settled",
    *(f"vision_{name}_error_rms" for name in VISION_ESTIMATES),
    "altitude_error_rms", "altitude_error_relative", "in_view_share", "in_view_share_settled",
    "losses", "lost_time", "longest_loss", "control_effort",
    *(f"chattering_{axis}" for axis in CHATTERING_AXES), "chattering_index", "phases",
)  # fmt: skip


def _col(result, spec: MissionSpec, role: str, name: str):
    return np.asarray(result[spec.column(role, name)], dtype=float)


def _rms(values) -> float:
    values = np.asarray(values, dtype=float)
    return float(np.sqrt(np.mean(values**2))) if values.size else math.nan


def _first(times, mask) -> float:
    index = np.flatnonzero(mask)
    return float(times[index[0]]) if index.size else math.nan


def mission_metrics(result: np.ndarray, spec: MissionSpec | None = None) -> dict:
    """Compute the metrics above; NaN where a quantity does not apply (e.g. never tracked)."""
    spec = spec or MissionSpec()
    lock_radius, settle = spec.lock_radius, spec.settle
    t = np.asarray(result["time"], dtype=float)
    col = lambda role, name: _col(result, spec, role, name)  # noqa: E731
    x, y = col("uav", "x"), col("uav", "y")
    xt, yt = col("target", "xt"), col("target", "yt")
    horizontal = np.hypot(x - xt, y - yt)
    phase = col("guidance", "phase")
    tracking = phase == TRACK_PHASE
    metrics: dict[str, float | int] = {}
    metrics["t_first_detection"] = _first(t, col("camera", "in_cca") > 0.5)
    t_track = _first(t, tracking)
    metrics["t_track"] = t_track
    after_track = tracking & (t >= t_track) if not math.isnan(t_track) else tracking
    t_lock = _first(t, after_track & (horizontal < lock_radius))
    metrics["t_lock"] = t_lock
    metrics["time_to_lock"] = t_lock - t_track
    # the windows after lock and settled: every sample from then on, lost time included
    locked = t >= t_lock if not math.isnan(t_lock) else np.zeros_like(tracking)
    settled = t >= t_track + settle if not math.isnan(t_track) else np.zeros_like(tracking)
    metrics["horizontal_error_rms_after_lock"] = _rms(horizontal[locked])
    metrics["horizontal_error_max_after_lock"] = (
        float(horizontal[locked].max()) if locked.any() else math.nan
    )
    metrics["horizontal_error_rms_settled"] = _rms(horizontal[settled])
    metrics["horizontal_error_max_settled"] = (
        float(horizontal[settled].max()) if settled.any() else math.nan
    )

    valid = after_track & (col("vision", "valid") > 0.5)
    z_d = col("vision", "z_d")
    truths = vision_truths(result, spec)  # at the optical centre, as the estimates
    z_rel_true = truths["z_rel"]
    image_time = col("camera", "frame") / spec.frame_rate
    for name, truth in truths.items():
        at_image = np.interp(image_time, t, truth)
        metrics[f"vision_{name}_error_rms"] = _rms((col("vision", name) - at_image)[valid])
    metrics["altitude_error_rms"] = _rms((z_rel_true - z_d)[settled & valid])
    metrics["altitude_error_relative"] = (
        metrics["altitude_error_rms"] / float(np.mean(z_d[settled & valid]))
        if (settled & valid).any()
        else math.nan
    )

    visible = col("camera", "visible") > 0.5
    in_window = visible[locked]
    metrics["in_view_share"] = float(in_window.mean()) if in_window.size else math.nan
    metrics["in_view_share_settled"] = (
        float(visible[(t >= t_track + spec.in_view_settle)].mean())
        if not math.isnan(t_track) and (t >= t_track + spec.in_view_settle).any()
        else math.nan
    )
    metrics.update(_losses(t, locked & (~visible | ~tracking), locked.any()))

    squares = sum(col("uav", f"w{i}_actual") ** 2 for i in range(1, 5))
    metrics["control_effort"] = float(np.trapezoid(squares, t)) if t.size > 1 else 0.0
    metrics.update(_chattering(result, spec, t, t_track))
    metrics["phases"] = _phase_order(phase)
    return metrics


def _chattering(result, spec: MissionSpec, t, t_track: float) -> dict:
    """``chattering_<axis>`` (roll U2, pitch U3, yaw U4) and their sum ``chattering_index``
    [N m/s]: the total variation of the torque from ``t_track`` to the end, per second.

    From the controller's own ``U?_total_variation`` (summed at its step) when recorded: the
    difference of the running sum over the window. Else from the recorded torques, which
    under-counts a law that switches faster than the recording (docs/metrics.md)."""
    window = t >= t_track if not math.isnan(t_track) else np.zeros(t.shape, dtype=bool)
    duration = float(t[window][-1] - t[window][0]) if window.sum() > 1 else 0.0
    out = {}
    for axis, i in zip(CHATTERING_AXES, (2, 3, 4)):
        if duration <= 0.0:
            out[f"chattering_{axis}"] = math.nan
            continue
        running = spec.column("controller", f"U{i}_total_variation")
        if running in result.dtype.names:
            values = np.asarray(result[running], dtype=float)[window]
            variation = values[-1] - values[0]
        else:
            variation = np.abs(np.diff(_col(result, spec, "controller", f"U{i}")[window])).sum()
        out[f"chattering_{axis}"] = float(variation / duration)
    out["chattering_index"] = sum(out[f"chattering_{axis}"] for axis in CHATTERING_AXES)
    return out


def _losses(t, lost, locked: bool) -> dict:
    """``losses``, ``lost_time`` and ``longest_loss`` of the samples marked ``lost``: each
    sample lasts until the next one (the last: not at all); an episode is a run of lost
    samples. Without a lock: no loss, and no lost time (NaN: it does not apply)."""
    if not lost.any():
        nothing = 0.0 if locked else math.nan
        return {"losses": 0, "lost_time": nothing, "longest_loss": nothing}
    durations = np.diff(t, append=t[-1])
    edges = np.diff(np.concatenate(([0], lost.astype(np.int8), [0])))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    episodes = [float(durations[a:b].sum()) for a, b in zip(starts, ends)]
    return {"losses": len(episodes), "lost_time": float(sum(episodes)),
            "longest_loss": max(episodes)}  # fmt: skip


def _phase_order(phase) -> list[int]:
    """The sequence of distinct phases in order of appearance (e.g. [0, 1, 2])."""
    order: list[int] = []
    for value in phase.astype(int):
        if not order or order[-1] != value:
            order.append(int(value))
    return order
