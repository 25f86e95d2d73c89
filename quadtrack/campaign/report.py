"""A campaign's outputs: the table of runs, the summary and the figures (from ``runs.jsonl``).

* table: one row per run (index, parameters, seed, status, error, every metric, the
  ``quadtrack run`` command that reproduces it) as ``runs.csv`` and ``runs.parquet``;
* summary: success rate by the campaign's criterion (``success:``, default: status ok,
  settled horizontal RMS error <= 0.15 m, settled in-view share >= 0.99) and quantiles of every
  metric, as ``summary.json`` and ``summary.md``;
* figures: the distribution of the tracking error, and every metric against each varied
  parameter (``figures/``).
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from orchestrator.engine.run_record import portable_path
from orchestrator.plots import quiet_numerics

from .spec import EXECUTION_COLUMNS, STATUSES, Campaign


def is_success(record: dict, criterion: dict) -> bool:
    if record["status"] != "ok":
        return False
    for metric, bound in criterion.items():
        value = record["metrics"].get(metric)
        if value is None or not math.isfinite(value):
            return False
        if "min" in bound and value < bound["min"]:
            return False
        if "max" in bound and value > bound["max"]:
            return False
    return True


def table_rows(campaign: Campaign, records: list[dict]) -> list[dict]:
    """One flat row per run: index, parameters, seed, status, success, error, metrics,
    command, wall time and worker."""
    metric_names: list[str] = []
    for record in records:
        for name in record["metrics"]:
            if name not in metric_names:
                metric_names.append(name)
    rows = []
    for record in records:
        row: dict[str, Any] = {"index": record["index"]}
        for key in campaign.varied:
            row[key] = record["params"].get(key)
        row["seed"] = record["seed"]
        row["status"] = record["status"]
        row["success"] = is_success(record, campaign.success)
        row["error"] = record["error"]
        for name in metric_names:
            value = record["metrics"].get(name)
            if isinstance(value, list):
                value = "-".join(str(v) for v in value)
            row[name] = value
        row["command"] = record["command"]
        row["wall_time"] = record.get("wall_time")
        row["worker"] = record.get("worker")
        rows.append(row)
    return rows


def write_table(rows: list[dict], out: Path) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    columns = list(rows[0]) if rows else ["index"]
    with open(out / "runs.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=columns)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: ("" if v is None else v) for k, v in row.items()})
    arrays = {}
    for name in columns:
        values = [row.get(name) for row in rows]
        kinds = {type(v) for v in values if v is not None}
        if kinds <= {int, float} and float in kinds:
            values = [None if v is None else float(v) for v in values]
        elif len(kinds) > 1:
            values = [None if v is None else str(v) for v in values]
        arrays[name] = pa.array(values)
    pq.write_table(pa.table(arrays), out / "runs.parquet")


def _numeric_metrics(rows: list[dict], campaign: Campaign) -> list[str]:
    skip = {"index", "seed", "status", "success", "error", "command", "worker", "phases"}
    skip |= set(campaign.varied) | set(EXECUTION_COLUMNS)
    names = []
    for name in rows[0] if rows else ():
        if name in skip:
            continue
        values = [r[name] for r in rows if r[name] is not None]
        if all(isinstance(v, int | float) and not isinstance(v, bool) for v in values):
            names.append(name)
    return names


def summarize(campaign: Campaign, rows: list[dict], total: int, out: Path) -> dict:
    quantiles = (0.0, 0.05, 0.25, 0.5, 0.75, 0.95, 1.0)
    statuses = {s: sum(r["status"] == s for r in rows) for s in STATUSES}
    successes = sum(r["success"] for r in rows)
    metrics = {}
    for name in _numeric_metrics(rows, campaign):
        values = np.array(
            [r[name] for r in rows if r["status"] == "ok" and r[name] is not None], dtype=float
        )
        values = values[np.isfinite(values)]
        entry = {"count": int(values.size)}
        if values.size:
            entry["mean"] = float(values.mean())
            entry["std"] = float(values.std())
            for q in quantiles:
                entry[f"q{round(100 * q):02d}"] = float(np.quantile(values, q))
        metrics[name] = entry
    failures = [
        {"index": r["index"], "status": r["status"], "error": r["error"], "command": r["command"]}
        for r in rows
        if r["status"] != "ok"
    ]
    return {
        "campaign": portable_path(campaign.source),
        "out": str(out),
        "base": portable_path(campaign.base),
        "campaign_seed": campaign.seed,
        "runs_planned": campaign.runs,
        "runs_selected": total,
        "runs_completed": len(rows),
        "statuses": statuses,
        "success_criterion": {
            "status": "ok",
            **{k: v for k, v in campaign.success.items()},
        },
        "successes": int(successes),
        "success_rate": successes / len(rows) if rows else math.nan,
        "varied": campaign.varied,
        "metrics": metrics,
        "failures": failures,
        "wall_time_total": float(sum(r["wall_time"] or 0.0 for r in rows)),
    }


def _criterion_text(criterion: dict) -> str:
    parts = ["status ok"]
    for metric, bound in criterion.items():
        if "min" in bound:
            parts.append(f"{metric} >= {bound['min']:g}")
        if "max" in bound:
            parts.append(f"{metric} <= {bound['max']:g}")
    return " and ".join(parts)


def summary_markdown(summary: dict, campaign: Campaign) -> str:
    lines = [
        f"# Campaign {campaign.name}",
        "",
        f"- campaign: `{summary['campaign']}`, base config: `{summary['base']}`",
        f"- campaign seed {summary['campaign_seed']}; runs: {summary['runs_completed']} completed "
        f"of {summary['runs_selected']} selected ({summary['runs_planned']} in the spec)",
        "- statuses: " + ", ".join(f"{k} {v}" for k, v in summary["statuses"].items()),
        f"- success: **{summary['successes']} / {summary['runs_completed']} = "
        f"{100 * summary['success_rate']:.1f} %** ({_criterion_text(campaign.success)}; "
        "a metric that does not apply, e.g. never tracked, fails)",
        f"- varied: {', '.join(f'`{k}`' for k in summary['varied'])}",
        f"- wall time of the runs (sum over runs): {summary['wall_time_total']:.0f} s",
        "",
        "## Metrics (runs with status ok)",
        "",
        "| metric | n | mean | min | 5 % | 25 % | median | 75 % | 95 % | max |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for name, entry in summary["metrics"].items():
        if not entry["count"]:
            lines.append(f"| {name} | 0 |" + " |" * 8)
            continue
        cells = [entry[k] for k in ("mean", "q00", "q05", "q25", "q50", "q75", "q95", "q100")]
        lines.append(
            f"| {name} | {entry['count']} | " + " | ".join(f"{c:.4g}" for c in cells) + " |"
        )
    if summary["failures"]:
        lines += ["", "## Runs that did not complete", ""]
        for failure in summary["failures"]:
            lines.append(f"- run {failure['index']} ({failure['status']}): {failure['error']}")
            lines.append(f"  `{failure['command']}`")
    return "\n".join(lines) + "\n"


def write_figures(campaign: Campaign, rows: list[dict], out: Path) -> list[Path]:
    """``error_distribution.png`` (histogram and box plot of the tracking errors) and one
    ``vs_<param>.png`` per varied parameter (every metric against it)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = out / "figures"
    folder.mkdir(exist_ok=True)
    ok = [r for r in rows if r["status"] == "ok"]
    written = []
    errors = [
        n
        for n in ("horizontal_error_rms_settled", "horizontal_error_rms_after_lock")
        if any(r.get(n) is not None for r in ok)
    ]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for name in errors:
        values = [r[name] for r in ok if r.get(name) is not None]
        axes[0].hist(values, bins=min(30, max(5, len(values) // 3)), alpha=0.6, label=name)
    bound = campaign.success.get("horizontal_error_rms_settled", {}).get("max")
    if bound is not None:
        axes[0].axvline(bound, color="k", linestyle="--", label=f"success bound {bound:g} m")
    axes[0].set_xlabel("horizontal tracking error RMS [m]")
    axes[0].set_ylabel("runs")
    axes[0].legend(fontsize=7)
    data = [[r[n] for r in ok if r.get(n) is not None] for n in errors]
    if data:
        axes[1].boxplot(data)
        axes[1].set_xticks(
            range(1, len(errors) + 1), [n.replace("horizontal_", "") for n in errors]
        )
    axes[1].set_ylabel("[m]")
    fig.suptitle(f"{campaign.name}: {len(ok)} completed runs of {len(rows)}")
    fig.tight_layout()
    path = folder / "error_distribution.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    written.append(path)

    metrics = _numeric_metrics(rows, campaign)
    good = [r for r in ok if r["success"]]
    bad = [r for r in ok if not r["success"]]
    cols = 5
    nrows = max(1, math.ceil(len(metrics) / cols))
    for key in campaign.varied:
        if not all(isinstance(r[key], int | float) and not isinstance(r[key], bool) for r in ok):
            continue
        fig, axes = plt.subplots(nrows, cols, figsize=(2.8 * cols, 2.0 * nrows), squeeze=False)
        for ax, name in zip(axes.flat, metrics):
            for group, style in ((good, "b."), (bad, "r.")):
                xs = [r[key] for r in group]
                ys = [np.nan if r[name] is None else r[name] for r in group]
                ax.plot(xs, ys, style, markersize=3)
            ax.set_title(name, fontsize=6, pad=2)
            ax.tick_params(labelsize=5, pad=1)
            ax.locator_params(nbins=3)
        for ax in list(axes.flat)[len(metrics) :]:
            ax.axis("off")
        fig.suptitle(f"metrics against {key} (red: not a success)", fontsize=8)
        fig.subplots_adjust(left=0.05, right=0.98, bottom=0.04, top=0.93, wspace=0.35, hspace=0.5)
        path = folder / f"vs_{key.replace('.', '_')}.png"
        fig.savefig(path, dpi=60)
        plt.close(fig)
        written.append(path)
    return written


def write_outputs(
    campaign: Campaign, records: list[dict], out: Path, total: int, figures: bool = True
) -> dict:
    rows = table_rows(campaign, records)
    write_table(rows, out)
    with quiet_numerics():
        summary = summarize(campaign, rows, total, out)
        (out / "summary.json").write_text(json.dumps(summary, indent=2, default=str) + "\n")
        (out / "summary.md").write_text(summary_markdown(summary, campaign))
        if rows and figures:
            write_figures(campaign, rows, out)
    return summary
