"""A campaign's outputs: the table of runs, the summary and the figures (from ``runs.jsonl``).

* table: one row per run (index, parameters, seed, status, error, every metric, the
  ``quadtrack run`` command that reproduces it) as ``runs.csv`` and ``runs.parquet``;
* summary: success rate by the campaign's criterion (``success:``, default: status ok,
  settled horizontal RMS error <= 0.15 m, settled in-view share >= 0.99) and quantiles of every
  metric, as ``summary.json`` and ``summary.md``;
* figures: the distribution of the tracking error, and the headline metrics against each
  varied parameter (``figures/``, :mod:`quadtrack.campaign.figures`).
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

from .figures import write_figures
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


def numeric_metrics(rows: list[dict], campaign: Campaign) -> list[str]:
    """The metrics of the table whose values are numbers (or None), in its order."""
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
    for name in numeric_metrics(rows, campaign):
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
            write_figures(campaign, rows, out, numeric_metrics(rows, campaign))
    return summary
