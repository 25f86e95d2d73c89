"""``report.html``: one self-contained page of a run, beside its figures.

Everything is inline (uPlot, the page's style and scripts from ``static/``, and the run's
rows as JSON), so the file opens from the file system, without a server and without a
network: the metrics table, the top view and the camera's projected target at a slider's
time, the estimated against the true errors and any recorded variable as interactive
charts (zoom by dragging, values under the cursor), and links to the figures beside it.

The rows are those of the result thinned to at most :data:`ROWS` (every ``k``-th row, the
last one kept), each value to :data:`DIGITS` significant digits: a 120 s mission is about
2 MB.
"""

from __future__ import annotations

import html
import json
import math
from pathlib import Path

import numpy as np

from .camera import describe
from .mission import MissionView

STATIC = Path(__file__).parent / "static"
#: Rows of the report's data at most, and the significant digits of each value.
ROWS = 3000
DIGITS = 6
#: The variables plotted when the report opens (those the run recorded).
PLOTTED = ("uav.z", "truth.horizontal", "uav.phi", "uav.theta", "controller.U2", "camera.r_cca")


def _column_text(values: np.ndarray) -> str:
    return "[" + ",".join(f"{v:.{DIGITS}g}" if math.isfinite(v) else "null" for v in values) + "]"


def _data(result: np.ndarray, spec, camera_values: dict | None) -> tuple[str, MissionView | None]:
    names = list(result.dtype.names)
    block = np.column_stack([np.asarray(result[n], dtype=np.float64) for n in names])
    mission = MissionView.of(names, None if spec is None else spec.as_dict())
    if mission is not None:
        block = mission.extend(block)
        names = names + mission.derived
    stride = max(1, -(-len(block) // ROWS))
    picked = block[::stride]
    if stride > 1 and picked[-1, 0] != block[-1, 0]:
        picked = np.vstack([picked, block[-1:]])
    page = None if mission is None else mission.page(describe(camera_values))
    columns = ",".join(_column_text(picked[:, i]) for i in range(picked.shape[1]))
    header = {
        "names": names,
        "units": [""] * len(names),
        "mission": page,
        "plotted": [n for n in PLOTTED if n in names] or names[1:5],
    }
    text = json.dumps(header)[:-1] + ', "columns": [' + columns + "]}"
    return text.replace("</", "<\\/"), mission


def _metrics_table(metrics: dict | None) -> str:
    if not metrics:
        return "<p class='muted'>No metrics.</p>"
    rows = []
    for name, value in metrics.items():
        if value is None:  # NaN in metrics.json: not defined for this run
            shown = "-"
        elif isinstance(value, float):
            shown = "-" if not math.isfinite(value) else f"{value:.4g}"
        elif isinstance(value, dict | list):
            shown = html.escape(json.dumps(value))
        else:
            shown = html.escape(str(value))
        rows.append(f"<tr><th>{html.escape(name)}</th><td class='v'>{shown}</td></tr>")
    return "<table class='metrics'>" + "".join(rows) + "</table>"


def _inline(name: str) -> str:
    return (STATIC / name).read_text().replace("</script", "<\\/script")


def report_html(result: np.ndarray, spec, metrics: dict | None, title: str,
                figures=(), camera_values: dict | None = None) -> str:  # fmt: skip
    """The text of the report (see the module docstring)."""
    data, _mission = _data(result, spec, camera_values)
    links = "".join(f"<li><a href='{html.escape(f)}'>{html.escape(f)}</a></li>" for f in figures)
    figures_panel = (f"<section class='panel wide'><h2>Figures</h2><ul>{links}</ul></section>"
                     if links else "")  # fmt: skip
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>quadtrack report: {html.escape(title)}</title>
<link rel="icon" href="data:,">
<style>{(STATIC / "vendor" / "uPlot.min.css").read_text()}</style>
<style>{(STATIC / "style.css").read_text()}</style>
</head><body>
<header><div class="brand">quadtrack report <span class="muted">{html.escape(title)}</span></div>
<div class="facts"><span id="phase" class="badge phase mission">-</span>
<span id="lock" class="badge lock mission">-</span></div></header>
<div class="replay"><input id="slider" type="range" min="0" max="1000" step="1" value="1000"
aria-label="time"><span id="slider-time" class="muted"></span></div>
<main>
<section class="panel mission"><h2>Top view</h2><canvas id="top" width="640" height="560"></canvas>
<div class="legend"><span><i class="swatch" style="background:#1f77b4"></i>UAV (cross)</span>
<span><i class="swatch" style="background:#ff7f0e"></i>search</span>
<span><i class="swatch" style="background:#2ca02c"></i>track</span>
<span><i class="swatch" style="background:#d62728"></i>lost</span>
<span><i class="swatch dashed"></i>target</span></div></section>
<section class="panel mission"><h2>Camera image <span class="muted">(the target's recorded
pixels)</span></h2><canvas id="camera" width="640" height="480"></canvas></section>
<section class="panel wide"><h2>Metrics</h2>{_metrics_table(metrics)}</section>
<section class="panel wide mission"><h2>Estimated against true errors <span class="muted">(while
the estimate is valid; drag to zoom, double-click to reset)</span></h2>
<div id="errors" class="charts"></div></section>
<section class="panel wide"><h2>Variables</h2><div class="picker">
<input id="var-input" list="var-names" placeholder="component.variable" autocomplete="off">
<datalist id="var-names"></datalist><button id="var-add" type="button">Plot</button></div>
<div id="var-charts" class="charts"></div></section>
{figures_panel}
</main>
<script type="application/json" id="run-data">{data}</script>
<script>{_inline("vendor/uPlot.iife.min.js")}</script>
<script>{_inline("draw.js")}</script>
<script>{_inline("report.js")}</script>
</body></html>
"""


def write_report(out, result: np.ndarray, spec, metrics: dict | None = None,
                 camera_values: dict | None = None) -> Path:  # fmt: skip
    """Write ``<out>/report.html`` (linking the PNG figures found beside it); returns it."""
    out = Path(out)
    figures = sorted(p.name for p in out.glob("*.png"))
    text = report_html(result, spec, metrics, out.name, figures, camera_values)
    path = out / "report.html"
    temporary = out / ".report.html.tmp"
    temporary.write_text(text)
    temporary.replace(path)
    return path


def mission_after_run(spec, system, result, out) -> str | None:
    """The ``mission:`` section's hook with the report: metrics and figures
    (:mod:`quadtrack.mission.outputs`), then ``report.html`` beside them."""
    from ..mission.outputs import after_run

    note = after_run(spec, system, result, out)
    if note is not None:  # nothing to report on
        return note
    camera = next((c for c in system.components if c.name == spec.roles.get("camera")), None)
    metrics = _read_metrics(Path(out))
    write_report(out, result, spec, metrics, dict(camera.values) if camera else None)
    return None


def _read_metrics(out: Path) -> dict | None:
    try:
        value = json.loads((out / "metrics.json").read_text())
    except (OSError, ValueError):
        return None
    return value if isinstance(value, dict) else None


def report_run(folder) -> Path | None:
    """Write ``report.html`` of the mission run in ``folder`` (``quadtrack plot``); None for
    a run without a mission."""
    from ..mission.outputs import load_run

    folder = Path(folder)
    result, spec = load_run(folder)
    if spec is None:
        return None
    values = read_record(folder).get("component_values") or {}
    camera = values.get(spec.roles.get("camera")) if isinstance(values, dict) else None
    return write_report(folder, result, spec, _read_metrics(folder),
                        camera if isinstance(camera, dict) else None)  # fmt: skip


def read_record(folder: Path) -> dict:
    """``run.json`` of ``folder`` ({} when absent or unreadable)."""
    try:
        record = json.loads((Path(folder) / "run.json").read_text())
    except (OSError, ValueError):
        return {}
    return record if isinstance(record, dict) else {}
