"""A mission run's outputs: ``metrics.json`` and the figures, from a run or from its folder.

``write_mission`` is what the ``mission:`` section does after a completed run;
``plot_run``/``compare_runs``/``animate_run`` redraw from a folder written by
``quadtrack run`` (``result.csv`` and ``run.json``, whose ``sections.mission`` holds the
:class:`~quadtrack.mission.spec.MissionSpec` of the run).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from orchestrator.engine.results import write_json
from orchestrator.errors import ConfigError, one_line
from orchestrator.plots import quiet_numerics
from orchestrator.structure import Section

from .metrics import mission_metrics
from .spec import FIGURE_COLUMNS, REQUIRED, MissionSpec, check_section


def write_mission(out: str | Path, result: np.ndarray, spec: MissionSpec) -> dict:
    """Write ``metrics.json`` (and the figures, unless ``spec.figures`` is false)."""
    out = Path(out)
    with quiet_numerics():
        metrics = mission_metrics(result, spec)
        write_json(out / "metrics.json", metrics)
        if spec.figures:
            from .figures import mission_figures

            mission_figures(result, out, spec)
    return metrics


def after_run(spec: MissionSpec, system, result, out) -> str | None:
    """The section's hook: metrics and figures of a run (``result`` None: the run was
    streaming-only, its result too large to hold in memory); returns a note when skipped."""
    if result is None:
        return ("metrics and figures skipped: the result was streamed only (too large to "
                f"hold in memory); quadtrack plot {out} draws them from result.csv")  # fmt: skip
    if len(result) < 2:
        return f"metrics and figures skipped: {len(result)} row(s) recorded"
    write_mission(out, result, spec)
    return None


def _read_columns(spec: MissionSpec) -> list[str]:
    """What the metrics (and, with ``figures``, the figures) read of the result."""
    figures = [spec.column(role, name) for role, names in FIGURE_COLUMNS.items()
               for name in names] if spec.figures else []  # fmt: skip
    return _columns(spec) + figures


#: The files a mission run writes beside result.csv and run.json (an earlier run's are
#: removed when a new one starts in the folder).
OUTPUTS = ("metrics.json", "fig*.png", "animation.gif", "time_series.png")
#: The ``mission:`` config section: checked at load, metrics and figures after a run.
SECTION = Section(check_section, after_run, columns=_read_columns, outputs=OUTPUTS)


def load_run(folder: str | Path):
    """``(result, spec)`` of a run folder written by ``quadtrack run``; ``spec`` is None for
    a run without a ``mission:`` section (its run.json says so or, without one, the result
    lacks the columns the mission reads)."""
    from fmpy.util import read_csv

    folder = Path(folder)
    csv = folder / "result.csv"
    if not csv.is_file():
        raise ConfigError(f"{folder}: no result.csv (expected a folder written by quadtrack run)")
    info_path = folder / "run.json"
    try:
        info = json.loads(info_path.read_text()) if info_path.is_file() else {}
    except (OSError, ValueError) as error:
        raise ConfigError(f"{info_path}: not a readable run.json ({error})") from None
    sections = info.get("sections") if isinstance(info, dict) else None
    try:
        result = read_csv(str(csv))
    except Exception as error:  # numpy/fmpy raise plain exceptions for broken CSV
        raise ConfigError(f"{csv}: not a readable result.csv ({one_line(error)})") from None
    if result.dtype.names is None or "time" not in result.dtype.names or result.ndim != 1:
        raise ConfigError(f"{csv}: expected a time column and one column per variable")
    if len(result) < 2:
        raise ConfigError(f"{csv}: {len(result)} row(s): nothing to plot")
    if isinstance(sections, dict):  # a run.json that lists the run's sections
        mission = sections.get("mission")
        spec = None if not isinstance(mission, dict) else MissionSpec.from_dict(mission)
        return result, spec
    spec = MissionSpec()
    has_all = all(c in result.dtype.names for c in _columns(spec))
    return result, spec if has_all else None


def _columns(spec: MissionSpec) -> list[str]:
    """The recorded columns the mission's metrics and figures read."""
    return [spec.column(role, name) for role, names in REQUIRED.items() for name in names]


class _MissingColumns:
    """Turn a column the recording lacks (numpy's ``ValueError: no field of name x``) into a
    one-line ConfigError naming the file."""

    def __init__(self, folder):
        self.csv = Path(folder) / "result.csv"

    def __enter__(self):
        return self

    def __exit__(self, kind, error, trace):
        if isinstance(error, (ValueError, KeyError)) and "field" in str(error):
            name = str(error).split("name")[-1].strip(" '\"")
            raise ConfigError(f"{self.csv}: no column {name} (the mission's metrics and "
                              "figures need it: record it)") from None  # fmt: skip
        return False


def plot_run(folder: str | Path) -> Path:
    """Redraw the figures and ``metrics.json`` of a mission run folder, or the plain
    time-series plot (``time_series.png``) of any other run; returns the folder or file."""
    from orchestrator.plots import time_series

    result, spec = load_run(folder)
    if spec is None:
        return time_series({Path(folder).name: result}, Path(folder) / "time_series.png")
    with _MissingColumns(folder):
        write_mission(folder, result, MissionSpec.from_dict({**spec.as_dict(), "figures": True}))
    return Path(folder)


def compare_runs(folders, out=None):
    """Overlay the runs of ``folders``; returns ``(metrics by label, figure path)`` (no
    metrics, and the plain time series overlaid, when a run has no mission). A folder with
    ``metrics.json`` but no ``result.csv`` (the committed references of ``results/``) gives
    its metrics as written; the figure overlays the runs that have a result (None when fewer
    than two have one)."""
    from orchestrator.plots import time_series

    from .figures import compare_figure

    runs, specs, written = {}, {}, {}
    labels = run_labels(folders)
    for folder, label in zip(folders, labels):
        folder = Path(folder)
        if not (folder / "result.csv").is_file() and (folder / "metrics.json").is_file():
            written[label] = read_metrics(folder / "metrics.json")
            continue
        runs[label], specs[label] = load_run(folder)
    first = Path(folders[0])
    names = "_vs_".join(Path(f).name for f in folders)
    out = Path(out) if out else first.parent / f"compare_{names}"
    out.mkdir(parents=True, exist_ok=True)
    if any(spec is None for spec in specs.values()):
        if written:
            raise ConfigError(f"{next(iter(written))}: a mission's metrics.json, and "
                              f"{next(k for k, v in specs.items() if v is None)} has no mission: "
                              "expected runs of one kind")  # fmt: skip
        return {}, time_series(runs, out / "compare.png")
    with _MissingColumns(folders[0]), quiet_numerics():
        computed = {label: mission_metrics(runs[label], specs[label]) for label in runs}
        spec = next(iter(specs.values()), None)
        figure = compare_figure(runs, out / "compare.png", spec) if len(runs) > 1 else None
    metrics = {label: {**computed, **written}[label] for label in labels}
    return metrics, figure


def run_labels(folders) -> list[str]:
    """Each folder's name, or its last two parts where names repeat (runs/paper and
    results/paper), or its whole path."""
    paths = [Path(f) for f in folders]
    for parts in (1, 2):
        labels = ["/".join(p.parts[-parts:]) for p in paths]
        if len(set(labels)) == len(labels):
            return labels
    return [str(p) for p in paths]


def read_metrics(path: Path) -> dict:
    """A run's ``metrics.json`` (its nulls, the metrics that did not apply, as NaN)."""
    try:
        metrics = json.loads(path.read_text())
    except (OSError, ValueError) as error:
        raise ConfigError(f"{path}: not a readable metrics.json ({one_line(error)})") from None
    if not isinstance(metrics, dict):
        raise ConfigError(f"{path}: expected a mapping of metric names to values")
    return {k: float("nan") if v is None else v for k, v in metrics.items()}


def animate_run(folder: str | Path, out=None, fps: int = 10, speed: float = 4.0,
                progress=None) -> Path:  # fmt: skip
    """A GIF of a mission run (top view beside the camera image); for a run without a
    mission, the plain time-series plot instead (``time_series.png``). ``progress(done,
    total)``: after each frame of the GIF."""
    from orchestrator.plots import time_series

    from .animation import animate

    result, spec = load_run(folder)
    if spec is None:
        return time_series({Path(folder).name: result}, Path(folder) / "time_series.png")
    out = Path(out) if out else Path(folder) / "animation.gif"
    with _MissingColumns(folder):
        animate(
            result, out, spec, fps=fps, speed=speed, camera_values=_camera_values(folder, spec),
            progress=progress,
        )
    return out


def _camera_values(folder, spec: MissionSpec) -> dict:
    """The camera's parameter values of the run (run.json ``component_values``), or {}."""
    info_path = Path(folder) / "run.json"
    try:
        info = json.loads(info_path.read_text())
    except (OSError, ValueError):
        return {}
    values = info.get("component_values") if isinstance(info, dict) else None
    camera = values.get(spec.roles["camera"]) if isinstance(values, dict) else None
    camera = dict(camera) if isinstance(camera, dict) else {}
    if camera.get("render") == 1:  # the scene is rendered again: it must be one the Camera takes
        from fmus.camera import CameraModel
        from fmus.model import ModelError

        known = {v.name for v in CameraModel.VARIABLES}
        try:
            model = CameraModel(**{k: v for k, v in camera.items() if k in known})
            model.check_bounds()
            model.initialize()
        except (ModelError, ValueError, TypeError, OverflowError, IndexError) as error:
            raise ConfigError(f"{info_path}: component_values.{spec.roles['camera']}: "
                              f"{one_line(error)} (not a scene the Camera renders)") from None
    return camera
