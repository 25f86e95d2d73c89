"""A campaign's figures (``figures/`` of its output folder), from the rows of its table.

* ``error_distribution.png``: histogram and box plot of the settled tracking errors, with the
  success bound;
* ``vs_<parameter>.png``, one per varied numeric parameter: the headline metrics
  (:data:`HEADLINE`, those of the success criterion first) against the parameter's drawn
  value, one panel each with both axes labelled, successes and failures apart. Every metric
  of every run is in ``runs.csv``; the figure shows the few a reader looks at.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

#: The metrics a ``vs_`` figure shows, in order, with their axis labels.
HEADLINE = {
    "horizontal_error_rms_settled": "horizontal error RMS, settled [m]",
    "in_view_share_settled": "in view, settled [share]",
    "time_to_lock": "time to lock [s]",
    "horizontal_error_max_settled": "horizontal error max, settled [m]",
    "altitude_error_relative": "altitude error [relative]",
    "losses": "losses of the target",
    "chattering_index": "chattering index [N m/s]",
    "control_effort": "control effort [rad^2/s]",
}
#: Panels of a ``vs_`` figure (two rows of three).
PANELS = 6


def headline(metrics: list[str], success: dict) -> list[str]:
    """Up to :data:`PANELS` of ``metrics``: the success criterion's first, then
    :data:`HEADLINE`'s order, then the rest in the table's order."""
    order = [*success, *HEADLINE, *metrics]
    chosen = []
    for name in order:
        if name in metrics and name not in chosen:
            chosen.append(name)
    return chosen[:PANELS]


def vs_figure(key: str, rows: list[dict], metrics: list[str], success: dict):
    """The figure of ``metrics`` (at most :data:`PANELS`) against the varied parameter
    ``key`` over the completed ``rows``: blue a success, red not, the criterion's bound
    dashed."""
    import matplotlib.pyplot as plt

    shown = headline(metrics, success)
    cols = min(3, max(1, len(shown)))
    nrows = -(-len(shown) // cols) if shown else 1
    fig, axes = plt.subplots(nrows, cols, figsize=(4.2 * cols, 3.3 * nrows), squeeze=False)
    groups = (([r for r in rows if r["success"]], "tab:blue", "success"),
              ([r for r in rows if not r["success"]], "tab:red", "not a success"))  # fmt: skip
    for ax, name in zip(axes.flat, shown):
        for group, colour, label in groups:
            xs = [r[key] for r in group]
            ys = [np.nan if r[name] is None else r[name] for r in group]
            ax.plot(xs, ys, ".", color=colour, markersize=4, label=f"{label} ({len(group)})")
        for side in ("min", "max"):
            bound = success.get(name, {}).get(side)
            if bound is not None:
                ax.axhline(bound, color="k", ls="--", lw=0.8, label=f"success {side} {bound:g}")
        ax.set_xlabel(key)
        ax.set_ylabel(HEADLINE.get(name, name))
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=8)
    for ax in list(axes.flat)[len(shown) :]:
        ax.axis("off")
    if shown:
        axes.flat[0].legend(fontsize=7)
    fig.suptitle(f"The headline metrics against {key} (every metric: runs.csv)", fontsize=11)
    fig.tight_layout()
    return fig


def write_figures(campaign, rows: list[dict], out: Path, metrics: list[str]) -> list[Path]:
    """``error_distribution.png`` and the ``vs_<param>.png`` of the module docstring into
    ``out/figures``; ``metrics``: the table's numeric metrics."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = out / "figures"
    folder.mkdir(exist_ok=True)
    ok = [r for r in rows if r["status"] == "ok"]
    written = [_error_distribution(campaign, rows, ok, folder / "error_distribution.png")]
    for key in campaign.varied:
        if not all(isinstance(r[key], int | float) and not isinstance(r[key], bool) for r in ok):
            continue
        fig = vs_figure(key, ok, metrics, campaign.success)
        path = folder / f"vs_{key.replace('.', '_')}.png"
        fig.savefig(path, dpi=80)
        plt.close(fig)
        written.append(path)
    return written


def _error_distribution(campaign, rows: list[dict], ok: list[dict], path: Path) -> Path:
    import matplotlib.pyplot as plt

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
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
