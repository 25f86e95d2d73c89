"""The paper's figures (Fig. 7-14) for one mission run, a comparison overlay and an animation.

Every function takes the recorded result (structured array, ``component.variable`` columns)
and writes PNG (or GIF) files; axes carry units and the phases are shaded.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from fmus.guidance import CROSS, LOST, PHASE_NAMES, SEARCH, TRACK  # noqa: E402

from .spec import MissionSpec  # noqa: E402
from .truths import vision_truths  # noqa: E402

PHASE_COLORS = {CROSS: "tab:blue", SEARCH: "tab:orange", TRACK: "tab:green", LOST: "tab:red"}
#: The altitude reference z_d (eq 43) as every figure draws it: one look for one quantity.
Z_D_STYLE = {"color": "tab:purple", "ls": "-.", "lw": 1.0, "label": "desired z_d (eq 43)"}


class _Columns:
    def __init__(self, result, spec: MissionSpec | None = None):
        self.result = result
        self.spec = spec or MissionSpec()
        self.roles = self.spec.roles
        self.t = np.asarray(result["time"], dtype=float)

    def __call__(self, role, name):
        return np.asarray(self.result[f"{self.roles[role]}.{name}"], dtype=float)

    def truths(self):
        """The true values of the visual estimates, at the optical centre (:mod:`.truths`)."""
        return vision_truths(self.result, self.spec)

    def has(self, role, name):
        return f"{self.roles[role]}.{name}" in (self.result.dtype.names or ())


def _shade_phases(ax, c: _Columns):
    phase = c("guidance", "phase").astype(int)
    edges = np.flatnonzero(np.diff(phase)) + 1
    starts = np.concatenate([[0], edges])
    ends = np.concatenate([edges, [len(phase) - 1]])
    for s, e in zip(starts, ends):
        ax.axvspan(c.t[s], c.t[e], color=PHASE_COLORS.get(phase[s], "grey"), alpha=0.08, lw=0)


def _time_panel(ax, c: _Columns, ylabel: str):
    """The common finish of a time-series panel: phases shaded, label, grid, legend."""
    _shade_phases(ax, c)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")


def _phase_legend(fig):
    handles = [
        plt.Rectangle((0, 0), 1, 1, color=PHASE_COLORS[p], alpha=0.3) for p in sorted(PHASE_NAMES)
    ]
    fig.legend(
        handles,
        [PHASE_NAMES[p] for p in sorted(PHASE_NAMES)],
        loc="upper right",
        ncol=4,
        fontsize=8,
    )


def _save(fig, path: Path, bottom: float = 0.0) -> Path:
    """Lay out (the top 5 % for the title and legend, the ``bottom`` share for a caption),
    write ``path`` and close the figure."""
    fig.tight_layout(rect=(0, bottom, 1, 0.95))
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def _tracking(c):
    return c("guidance", "phase") == TRACK


def fig_visual_errors(c: _Columns, path: Path) -> Path:
    """Fig. 7 (sign) / 8 (saturation): estimated against true position and velocity errors
    during tracking."""
    track = _tracking(c) & (c("vision", "valid") > 0.5)
    truth = c.truths()
    fig, axes = plt.subplots(3, 2, figsize=(11, 8), sharex=True)
    for ax, name, unit in zip(
        axes.T.flat, ["ex", "ey", "ez", "dex", "dey", "dez"], ["m"] * 3 + ["m/s"] * 3
    ):
        t = np.where(track, c.t, np.nan)
        ax.plot(t, np.where(track, truth[name], np.nan), "k-", lw=1, label="true")
        ax.plot(
            t,
            np.where(track, c("vision", name), np.nan),
            "tab:red",
            lw=0.8,
            label="vision estimate",
        )
        ax.set_ylabel(f"{name} [{unit}]")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle(
        "Visual measurement: position and velocity errors (track phase)", x=0.02, ha="left"
    )
    return _save(fig, path)


def fig_vertical_distance(c: _Columns, path: Path) -> Path:
    """Fig. 9 (sign) / 10 (saturation): vision-based vertical distance against the truth,
    and z_d."""
    track = _tracking(c) & (c("vision", "valid") > 0.5)
    z_rel = c.truths()["z_rel"]
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.plot(c.t, z_rel, "k-", lw=1, label="true camera height above target")
    ax.plot(
        c.t,
        np.where(track, c("vision", "z_rel"), np.nan),
        "tab:red",
        lw=0.8,
        label="vision z_rel (eq 49)",
    )
    ax.plot(c.t, np.where(track, c("vision", "z_d"), np.nan), **Z_D_STYLE)
    _shade_phases(ax, c)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("height [m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.suptitle("Vision-based vertical distance", x=0.02, ha="left")
    _phase_legend(fig)
    return _save(fig, path)


def _path_by_phase(ax, c: _Columns, axes: tuple, label: str):
    """The UAV's path over ``axes`` (``("x", "y")`` or with ``"z"``), one colour per phase;
    returns the phase column."""
    phase = c("guidance", "phase").astype(int)
    for p, name in PHASE_NAMES.items():
        mask = phase == p
        if mask.any():
            coordinates = [np.where(mask, c("uav", a), np.nan) for a in axes]
            ax.plot(*coordinates, color=PHASE_COLORS[p], label=label.format(name))
    return phase


def fig_flight_3d(c: _Columns, path: Path) -> Path:
    """Fig. 11: the flight in 3-D coloured by phase, with the target's path."""
    fig = plt.figure(figsize=(8, 6))
    ax = fig.add_subplot(projection="3d")
    _path_by_phase(ax, c, ("x", "y", "z"), "{}")
    ax.plot(c("target", "xt"), c("target", "yt"), np.zeros_like(c.t), "k--", lw=1, label="target")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend(fontsize=8)
    fig.suptitle("Flight in 3-D", x=0.02, ha="left")
    return _save(fig, path)


def search_circle(c: _Columns) -> tuple[tuple, float] | None:
    """The centre and radius of the first search circle the guidance flew: the search
    centre and the largest distance of its reference from it in that search (its reference
    flies out to the circle and along it: the level coverage radius R_cca it latched when
    the climb ended, not the camera's tilted one). None without a search, or when the
    search ended before the reference reached its circle."""
    phase = c("guidance", "phase").astype(int)
    search = np.flatnonzero(phase == SEARCH)
    if not len(search):
        return None
    gaps = np.flatnonzero(np.diff(search) > 1)  # a search after a loss: its own centre
    first = search[: gaps[0] + 1] if len(gaps) else search
    cx, cy = c.spec.search_centre
    distance = np.hypot(c("guidance", "x_ref")[first] - cx, c("guidance", "y_ref")[first] - cy)
    radius = float(np.max(distance))
    held = np.count_nonzero(np.abs(distance - radius) <= 1e-9 * max(radius, 1.0))
    if radius <= 0.0 or held < 2:  # the search ended before its reference reached the circle
        return None
    return (cx, cy), radius


def fig_top_view(c: _Columns, path: Path) -> Path:
    """Fig. 12: top view with the search circle flown and the camera coverage areas."""
    fig, ax = plt.subplots(figsize=(7, 7))
    phase = _path_by_phase(ax, c, ("x", "y"), "UAV, {}")
    ax.plot(c("target", "xt"), c("target", "yt"), "k--", lw=1, label="target")
    circle = search_circle(c)
    if circle is not None:
        centre, radius = circle
        label = f"search circle flown (level R_cca = {radius:.2f} m)"
        ax.add_patch(plt.Circle(centre, radius, fill=False, ls=":", color="tab:orange",
                                label=label))  # fmt: skip
    step = max(1, int(len(c.t) / 12))
    labelled = set()
    for k in range(0, len(c.t), step):
        if phase[k] in (SEARCH, TRACK):
            name = PHASE_NAMES[phase[k]]
            label = None if name in labelled else f"camera coverage area, {name}"
            labelled.add(name)
            ax.add_patch(
                plt.Circle(
                    (c("camera", "x_cca")[k], c("camera", "y_cca")[k]),
                    c("camera", "r_cca")[k],
                    fill=False,
                    lw=0.5,
                    color=PHASE_COLORS[phase[k]],
                    alpha=0.5,
                    label=label,
                )
            )
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    every = c.t[min(step, len(c.t) - 1)] - c.t[0]
    fig.suptitle("Top view: phases, search circle, camera coverage areas (inscribed circles, "
                 f"every {every:.0f} s)", x=0.02, ha="left", fontsize=10)  # fmt: skip
    return _save(fig, path)


def fig_attitude(c: _Columns, path: Path) -> Path:
    """Fig. 13: roll, pitch and yaw against their references."""
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    refs = [
        ("phi", "phi_ref", "controller"),
        ("theta", "theta_ref", "controller"),
        ("psi", "psi_d", "guidance"),
    ]
    for ax, (name, ref, role) in zip(axes, refs):
        if c.has(role, ref):
            ax.plot(c.t, np.degrees(c(role, ref)), "tab:red", lw=0.5, alpha=0.6, label=ref)
        ax.plot(c.t, np.degrees(c("uav", name)), "k-", lw=1, label=name, zorder=3)
        _time_panel(ax, c, f"{name} [deg]")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("Attitude and yaw control", x=0.02, ha="left")
    _phase_legend(fig)
    return _save(fig, path)


def fig_translation(c: _Columns, path: Path) -> Path:
    """Fig. 14: x, y, z against the target and the guidance references."""
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    for ax, axis in zip(axes, "xyz"):
        ax.plot(c.t, c("uav", axis), "k-", lw=1, label=f"UAV {axis}")
        ax.plot(c.t, c("guidance", f"{axis}_ref"), "tab:blue", ls="--", lw=0.8, label=f"{axis}_ref")
        if axis != "z":
            ax.plot(c.t, c("target", f"{axis}t"), "tab:red", lw=0.8, label=f"target {axis}")
        else:
            ax.plot(c.t, np.where(_tracking(c), c("vision", "z_d"), np.nan), **Z_D_STYLE)
        _time_panel(ax, c, f"{axis} [m]")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("Translation control", x=0.02, ha="left")
    fig.text(0.02, 0.01, TRANSLATION_CAPTION, fontsize=8, va="bottom", wrap=True)
    _phase_legend(fig)
    return _save(fig, path, bottom=0.06)


#: Why x_ref, y_ref leave the UAV's path in track (Fig. 14; docs/guidance.md).
TRANSLATION_CAPTION = (
    "In track x_ref, y_ref are the target's estimated position: the UAV's navigation position "
    "plus the visual error. Tracking without GPS (track_nav 1, paper.yaml) dead-reckons that "
    "position from the IMU since the last GPS fix, and it drifts: x_ref moves away from the "
    "UAV and the target by the drift, the UAV does not (the controller is given the error, "
    "not x_ref)."
)


#: The paper's figures: file name (the paper's number in ``{}``: the sign-function run's
#: number first, the saturation run's second) -> drawing function. In the paper Fig. 7 and 9
#: come from the run with sign(S), Fig. 8 and 10 from the run with sat(S/Phi); the other
#: figures have one number.
FIGURES = {
    "fig{}_visual_errors.png": ((7, 8), fig_visual_errors),
    "fig{}_vertical_distance.png": ((9, 10), fig_vertical_distance),
    "fig{}_flight_3d.png": ((11, 11), fig_flight_3d),
    "fig{}_top_view.png": ((12, 12), fig_top_view),
    "fig{}_attitude.png": ((13, 13), fig_attitude),
    "fig{}_translation.png": ((14, 14), fig_translation),
}


def figure_names(spec: MissionSpec | None = None) -> dict:
    """File name -> drawing function of a run's figures: numbered as the paper numbers them
    for the run's switching function (``spec.sign_function``: the controller's boundary
    layers are all 0)."""
    sign = (spec or MissionSpec()).sign_function
    return {
        pattern.format(f"{numbers[0 if sign else 1]:02d}"): draw
        for pattern, (numbers, draw) in FIGURES.items()
    }


def mission_figures(result: np.ndarray, out_dir: str | Path, spec: MissionSpec | None = None):
    """Write every figure of :func:`figure_names` into ``out_dir``; return their paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    c = _Columns(result, spec)
    return [draw(c, out_dir / name) for name, draw in figure_names(spec).items()]


def compare_figure(results: dict, out_path: str | Path, spec: MissionSpec | None = None) -> Path:
    """Overlay several runs (label -> result): horizontal error, altitude, U2 and U3."""
    fig, axes = plt.subplots(4, 1, figsize=(9, 9), sharex=True)
    for label, result in results.items():
        c = _Columns(result, spec)
        error = np.hypot(c("uav", "x") - c("target", "xt"), c("uav", "y") - c("target", "yt"))
        axes[0].plot(c.t, error, lw=0.8, label=label)
        axes[1].plot(c.t, c("uav", "z"), lw=0.8, label=label)
        axes[2].plot(c.t, c("controller", "U2"), lw=0.6, label=label)
        axes[3].plot(c.t, c("controller", "U3"), lw=0.6, label=label)
    for ax, label in zip(axes, ["horizontal error [m]", "z [m]", "U2 [N m]", "U3 [N m]"]):
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("Comparison of runs", x=0.02, ha="left")
    return _save(fig, Path(out_path))
