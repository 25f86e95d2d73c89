"""What the figures say, on a synthetic mission whose numbers are known: the top view's
search circle is the one the guidance's reference flew (not the camera's tilted coverage
radius), its coverage circles are in the legend, z_d looks the same in every figure, Fig. 14
says why x_ref leaves the UAV, a campaign's vs_ figure has a few labelled panels, and the
animation tells its progress frame by frame."""

from __future__ import annotations

import numpy as np
import pytest

from fmus.guidance import CROSS, SEARCH, TRACK
from quadtrack.campaign.figures import PANELS, vs_figure
from quadtrack.mission import figures
from quadtrack.mission.animation import animate
from quadtrack.mission.figures import Z_D_STYLE, _Columns, search_circle

CENTRE = (8.0, 7.0)  # the guidance's default search centre (MissionSpec.search_centre)
LEVEL = 9.56  # [m] the level coverage radius the reference flies
TILTED = 9.71  # [m] the camera's coverage radius as it banks along the circle


def mission(circle: bool = True) -> np.ndarray:
    """20 s at 10 ms: cross (0-2 s), search (2-14 s: out to the circle at 4 s, then along it
    at 1 rad/s; without ``circle`` still at the centre), track (14-20 s)."""
    t = np.round(np.arange(0.0, 20.0, 0.01), 9)
    phase = np.where(t < 2.0, CROSS, np.where(t < 14.0, SEARCH, TRACK)).astype(float)
    radius = np.clip((t - 2.0) / 2.0, 0.0, 1.0) * LEVEL if circle else np.zeros_like(t)
    angle = np.clip(t - 4.0, 0.0, None)
    x_ref, y_ref = CENTRE[0] + radius * np.cos(angle), CENTRE[1] + radius * np.sin(angle)
    xt, yt = 8.0 + 6.0 * np.cos(0.2 * t), 7.0 + 6.0 * np.sin(0.2 * t)
    columns = {
        "time": t, "guidance.phase": phase, "guidance.x_ref": x_ref, "guidance.y_ref": y_ref,
        "guidance.z_ref": np.full_like(t, 20.0), "uav.x": x_ref - 0.1, "uav.y": y_ref,
        "uav.z": np.full_like(t, 20.0), "target.xt": xt, "target.yt": yt,
        "camera.x_cca": x_ref, "camera.y_cca": y_ref, "camera.r_cca": np.full_like(t, TILTED),
        "camera.visible": (phase == TRACK).astype(float),
        "vision.z_rel": np.full_like(t, 4.5), "vision.z_d": np.full_like(t, 4.4),
        "vision.valid": np.ones_like(t),
    }  # fmt: skip
    for i, (du, dn) in enumerate([(-20, -20), (20, -20), (20, 20), (-20, 20)], start=1):
        columns[f"camera.u{i}"] = np.full_like(t, 320.0 + du)
        columns[f"camera.n{i}"] = np.full_like(t, 240.0 + dn)
    return np.rec.fromarrays(list(columns.values()), names=list(columns))


@pytest.fixture
def drawn(monkeypatch):
    """The figures drawn by a figure function, kept open instead of saved."""
    kept = []
    monkeypatch.setattr(figures, "_save", lambda fig, path, **_: kept.append(fig) or path)
    yield kept
    for fig in kept:
        figures.plt.close(fig)


def legend_texts(fig) -> list[str]:
    return [t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().texts]


def test_the_search_circle_is_the_level_radius_the_reference_flew(drawn, tmp_path):
    c = _Columns(mission())
    (centre, radius) = search_circle(c)
    assert centre == CENTRE and radius == pytest.approx(LEVEL, abs=1e-12)
    figures.fig_top_view(c, tmp_path / "top.png")
    texts = legend_texts(drawn[0])
    assert f"search circle flown (level R_cca = {LEVEL:.2f} m)" in texts
    assert not any(f"{TILTED:.1f}" in text for text in texts)
    # the coverage circles in the legend, once per phase they are drawn in
    assert texts.count("camera coverage area, search") == 1
    assert texts.count("camera coverage area, track") == 1


def test_no_search_circle_before_the_reference_reaches_it(drawn, tmp_path):
    c = _Columns(mission(circle=False))
    assert search_circle(c) is None
    figures.fig_top_view(c, tmp_path / "top.png")
    assert not any(text.startswith("search circle") for text in legend_texts(drawn[0]))


def test_z_d_looks_the_same_in_every_figure(drawn, tmp_path):
    c = _Columns(mission())
    c.truths = lambda: {"z_rel": np.full_like(c.t, 4.5)}
    figures.fig_vertical_distance(c, tmp_path / "v.png")
    figures.fig_translation(c, tmp_path / "t.png")
    looks = []
    for fig in drawn:
        lines = [ln for ax in fig.axes for ln in ax.lines if ln.get_label() == Z_D_STYLE["label"]]
        assert len(lines) == 1
        (line,) = lines
        looks.append((line.get_color(), line.get_linestyle(), line.get_linewidth()))
    assert looks[0] == looks[1] == (Z_D_STYLE["color"], "-.", Z_D_STYLE["lw"])


def test_fig14_says_why_x_ref_leaves_the_uav(drawn, tmp_path):
    figures.fig_translation(_Columns(mission()), tmp_path / "t.png")
    captions = [text.get_text() for text in drawn[0].texts]
    assert figures.TRANSLATION_CAPTION in captions and "dead-reckons" in figures.TRANSLATION_CAPTION


def test_a_vs_figure_has_a_few_labelled_panels_the_criterion_first():
    rng = np.random.default_rng(4)
    metrics = [f"metric_{i}" for i in range(20)] + ["time_to_lock", "in_view_share_settled",
                                                     "horizontal_error_rms_settled"]  # fmt: skip
    rows = [{"uav.m": float(m), "success": bool(m < 0.7), **{n: float(rng.random()) for n in
             metrics}} for m in rng.uniform(0.55, 0.75, 40)]  # fmt: skip
    success = {"horizontal_error_rms_settled": {"max": 0.15},
               "in_view_share_settled": {"min": 0.99}}  # fmt: skip
    fig = vs_figure("uav.m", rows, metrics, success)
    try:
        shown = [ax for ax in fig.axes if ax.axison]
        assert len(shown) == PANELS
        assert [ax.get_xlabel() for ax in shown] == ["uav.m"] * PANELS
        labels = [ax.get_ylabel() for ax in shown]
        assert labels[:3] == ["horizontal error RMS, settled [m]", "in view, settled [share]",
                              "time to lock [s]"]  # fmt: skip
        assert all(labels) and len(set(labels)) == PANELS
        # the criterion's bound drawn where it applies
        assert [ln.get_ydata()[0] for ln in shown[0].lines if ln.get_linestyle() == "--"] == [0.15]
    finally:
        figures.plt.close(fig)


def test_the_animation_tells_its_progress_and_draws_every_frame(tmp_path):
    told = []
    out = animate(mission(), tmp_path / "a.gif", fps=2, speed=4.0,
                  progress=lambda done, total: told.append((done, total)))  # fmt: skip
    from PIL import Image, ImageSequence

    frames = [np.asarray(f.convert("RGB")) for f in ImageSequence.Iterator(Image.open(out))]
    assert told == [(k, 10) for k in range(1, 11)] and len(frames) == 10
    # what moves is drawn over the background: the UAV's dot moves from frame to frame, and
    # the frames differ from the first (nothing left of an earlier frame but the path)
    for a, b in zip(frames, frames[1:]):
        assert np.mean(np.any(a != b, axis=2)) > 0.0005
