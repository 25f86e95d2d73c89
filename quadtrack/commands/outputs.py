"""``quadtrack plot``, ``compare`` and ``animate``: what a finished run's folder gives."""

from __future__ import annotations

import sys

from .options import count, examples, positive


def cmd_plot(args) -> int:
    from ..mission.outputs import plot_run

    written = plot_run(args.dir)
    if written.is_dir():
        from ..live.report import report_run

        report_run(args.dir)
        print(f"figures, metrics.json and report.html written to {written}")
    else:
        print(f"no mission in this run: time series written to {written}")
    return 0


def cmd_compare(args) -> int:
    from ..mission.outputs import compare_runs

    metrics, figure = compare_runs(args.dirs, args.out)
    if not metrics:
        print(f"not every run has a mission: time series overlaid in {figure}")
        return 0
    labels = list(metrics)
    names = [k for k in metrics[labels[0]] if k != "phases"]
    names += [k for label in labels[1:] for k in metrics[label] if k not in names + ["phases"]]
    print(f"{'metric':36s}" + "".join(f"{label:>22s}" for label in labels))
    for name in names:
        cells = "".join(_cell(metrics[label].get(name, float("nan"))) for label in labels)
        print(f"{name:36s}{cells}")
    if figure is None:
        print("figure: none (fewer than two of the runs have a result.csv; the others' "
              "metrics are their metrics.json)")  # fmt: skip
    else:
        print(f"figure: {figure}")
    return 0


def _cell(value) -> str:
    """A metric in the table: numbers as 5 significant digits, anything else as written."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        return f"{value:22.5g}"
    return f"{str(value)[:21]:>22s}"


class FrameBar:
    """The frames of a GIF made so far, as a progress bar on stderr (made at the first)."""

    def __init__(self):
        self.bar = None

    def __call__(self, done: int, total: int) -> None:
        if self.bar is None:
            from tqdm import tqdm

            self.bar = tqdm(total=total, unit="frame", desc="animation", file=sys.stderr)
        self.bar.update(done - self.bar.n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def cmd_animate(args) -> int:
    from ..mission.outputs import animate_run

    bar = FrameBar()
    try:
        out = animate_run(args.dir, args.out, fps=args.fps, speed=args.speed, progress=bar)
    finally:
        bar.close()
    if out.suffix == ".png":
        print(f"no mission in this run: time series written to {out}")
    else:
        print(f"animation written to {out}")
    return 0


def add_commands(sub) -> None:
    plot = sub.add_parser("plot", help="redraw the figures and metrics of a run folder",
                          epilog=examples("quadtrack plot runs/paper"))
    plot.add_argument("dir", help="a folder written by quadtrack run")
    plot.set_defaults(func=cmd_plot)

    compare = sub.add_parser(
        "compare", help="overlay runs and print their metrics side by side",
        epilog=examples("quadtrack compare runs/paper runs/paper_pid --out runs/cmp",
                        "quadtrack compare runs/paper results/paper results/paper_pid"),
    )  # fmt: skip
    compare.add_argument("dirs", nargs="+", help="folders written by quadtrack run")
    compare.add_argument("--out", default=None, help="folder for compare.png (default: "
                         "compare_A_vs_B beside the first run)")  # fmt: skip
    compare.set_defaults(func=cmd_compare)

    anim = sub.add_parser("animate", help="GIF: top view beside the camera image",
                          epilog=examples("quadtrack animate runs/paper --fps 5 --speed 8"))
    anim.add_argument("dir", help="a folder written by quadtrack run")
    anim.add_argument("--out", default=None, help="default: DIR/animation.gif")
    anim.add_argument("--fps", type=count(1), default=10, help="frames per second of the GIF")
    anim.add_argument(
        "--speed", type=positive, default=4.0, help="simulated seconds per second of GIF"
    )
    anim.set_defaults(func=cmd_animate)
