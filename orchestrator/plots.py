"""Plain time-series plots of any recorded result (no mission needed): one panel per
component, one line per recorded variable, up to :data:`PER_PANEL` per panel."""

from __future__ import annotations

import warnings
from contextlib import contextmanager
from pathlib import Path

import numpy as np

PER_PANEL = 8


@contextmanager
def quiet_numerics():
    """Summaries and figures of recorded data without numpy's and matplotlib's warnings: a
    NaN row, an empty or constant column are facts of the data (NaN metrics, a flat line, an
    empty legend), not problems of the code, and no warning reaches the user's terminal."""
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        warnings.filterwarnings("ignore", category=UserWarning, module="matplotlib")
        yield


def _panels(names) -> list[tuple[str, list[str]]]:
    """Columns grouped by component, split into panels of at most PER_PANEL lines."""
    groups: dict[str, list[str]] = {}
    for name in names:
        if name != "time":
            groups.setdefault(name.partition(".")[0], []).append(name)
    panels = []
    for component, columns in groups.items():
        for first in range(0, len(columns), PER_PANEL):
            panels.append((component, columns[first : first + PER_PANEL]))
    return panels


def time_series(results: dict, path: str | Path) -> Path:
    with quiet_numerics():
        return _time_series(results, path)


def _time_series(results: dict, path: str | Path) -> Path:
    """Every recorded column of the runs in ``results`` (label -> structured array) against
    time, the runs overlaid where they share a column; written to ``path`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names: list[str] = []
    for result in results.values():
        names += [n for n in result.dtype.names if n not in names]
    panels = _panels(names) or [("(nothing recorded)", [])]
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 2.2 * len(panels)), squeeze=False)
    for ax, (component, columns) in zip(axes[:, 0], panels):
        for label, result in results.items():
            for column in columns:
                if column in result.dtype.names:
                    prefix = f"{label}: " if len(results) > 1 else ""
                    values = np.asarray(result[column], dtype=float)
                    ax.plot(result["time"], values, lw=0.8, label=prefix + column)
        ax.set_title(component, fontsize=9, loc="left")
        ax.grid(alpha=0.3)
        if columns:
            ax.legend(fontsize=7, loc="upper right", ncol=2)
    axes[-1, 0].set_xlabel("time [s]")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path
