"""The ``quadtrack`` command line. Each sub-command is a small function over the Python API.

Errors the user can act on are printed as one line (``error: ...``) with the exit status of
their class (2 for bad input, 1 for a failed run); never a traceback.
"""

from __future__ import annotations

import argparse
import sys

from orchestrator.errors import CosimError, describe_error, silence_stdout


def cmd_build(args) -> int:
    from fmus.fmi.build import build_all

    for result in build_all(args.build_dir, force=args.force, fmi=args.fmi):
        state = "built" if result.rebuilt else "up to date"
        print(f"{result.model_name:24s} {state:11s} {result.path}")
    return 0


def cmd_validate(args) -> int:
    from .project import validate_fmus

    rows = validate_fmus(args.build_dir, fmi=args.fmi)
    print(f"{'FMU':24s} {'model description':20s} {'0.1 s alone':14s} {'wall [ms]':>9s}")
    for row in rows:
        described = "ok" if not row["problems"] else f"{len(row['problems'])} problem(s)"
        print(
            f"{row['model']:24s} {described:20s} {row['run'][:14]:14s} {1000 * row['seconds']:9.1f}"
        )
        for problem in row["problems"]:
            print(f"    {problem}")
        if row["run"] != "ok":
            print(f"    {row['run']}")
    failed = [r for r in rows if r["problems"] or r["run"] != "ok"]
    print(f"{len(rows) - len(failed)} of {len(rows)} FMI {args.fmi}.0 FMUs valid")
    return 1 if failed else 0


def cmd_run(args) -> int:
    from .run_command import cmd_run as run

    return run(args)


def cmd_view(args) -> int:
    from .live.launch import serve_run

    return serve_run(args.dir, host=args.host, port=args.port)


def cmd_plot(args) -> int:
    from .mission.outputs import plot_run

    written = plot_run(args.dir)
    if written.is_dir():
        from .live.report import report_run

        report_run(args.dir)
        print(f"figures, metrics.json and report.html written to {written}")
    else:
        print(f"no mission in this run: time series written to {written}")
    return 0


def cmd_compare(args) -> int:
    from .mission.outputs import compare_runs

    metrics, figure = compare_runs(args.dirs, args.out)
    if not metrics:
        print(f"not every run has a mission: time series overlaid in {figure}")
        return 0
    labels = list(metrics)
    names = [k for k in metrics[labels[0]] if k != "phases"]
    print(f"{'metric':36s}" + "".join(f"{label:>22s}" for label in labels))
    for name in names:
        cells = "".join(f"{metrics[label][name]:22.5g}" for label in labels)
        print(f"{name:36s}{cells}")
    print(f"figure: {figure}")
    return 0


def cmd_animate(args) -> int:
    from .mission.outputs import animate_run

    out = animate_run(args.dir, args.out, fps=args.fps, speed=args.speed)
    if out.suffix == ".png":
        print(f"no mission in this run: time series written to {out}")
    else:
        print(f"animation written to {out}")
    return 0


def cmd_info(args) -> int:
    from pathlib import Path

    from orchestrator.fmi.archive import unpacked
    from orchestrator.fmi.info import describe

    from .project import models

    target = args.fmu
    known = models(args.fmi)
    if str(target).lower().endswith(".ssp"):
        from orchestrator.errors import ConfigError

        raise ConfigError(f"{target}: an SSP (a system of FMUs), expected an FMU; "
                          "quadtrack run runs an SSP")  # fmt: skip
    if target in known:
        target = known[target]()
    elif not Path(target).exists():
        from orchestrator.errors import ConfigError
        from orchestrator.problems import close

        raise ConfigError(f"{target}: no such FMU file and not one of the project's models "
                          f"({', '.join(sorted(known))}){close(target, known)}")  # fmt: skip
    _folder, description = unpacked(Path(target))
    print("\n".join(describe(description, target)))
    return 0


# -- interoperability: SSP export -----------------------------------------------------------


def cmd_export_ssp(args) -> int:
    from .project import load, write_ssp

    path = write_ssp(load(args.config, args.set, args.fmi, stop=args.stop), args.output)
    print(f"SSP written to {path}")
    return 0


def add_interop_commands(sub) -> None:
    export = sub.add_parser("export-ssp", help="write a config as an SSP 1.0 archive (.ssp)")
    export.add_argument("config", help="YAML config (or an .ssp to rewrite)")
    export.add_argument("-o", "--output", required=True, help="the .ssp file to write")
    export.add_argument("--stop", type=float, default=None, help="override experiment.stop [s]")
    export.add_argument(
        "--set", action="append", default=[], metavar="COMP.VAR=VALUE",
        help="override a parameter or start value (or any dotted key); repeatable",
    )  # fmt: skip
    add_fmi_option(export)
    export.set_defaults(func=cmd_export_ssp)


def cmd_sweep(args) -> int:
    from .campaign.sweep import sweep

    summary = sweep(
        args.campaign,
        out=args.out,
        workers=args.workers,
        scheduler=args.scheduler,
        runs=args.runs,
        save_runs=True if args.save_runs else None,
        in_process=True if args.in_process else None,
    )
    statuses = ", ".join(f"{k} {v}" for k, v in summary["statuses"].items())
    print(
        f"{summary['runs_completed']} runs ({statuses}); success {summary['successes']}/"
        f"{summary['runs_completed']}; {summary['out']}/summary.md"
    )
    return 0


def add_sweep_command(sub) -> None:
    sweep = sub.add_parser("sweep", help="run a Monte Carlo / parameter campaign on Dask")
    sweep.add_argument("campaign", help="campaign YAML (docs/campaigns.md)")
    sweep.add_argument(
        "--workers", type=_count(0), default=2, help="local worker processes; 0: here"
    )
    sweep.add_argument("--scheduler", default=None, help="tcp://host:port of a Dask cluster")
    sweep.add_argument("--out", default=None, help="output folder (default: runs/<name>)")
    sweep.add_argument(
        "--runs", type=_count(1), default=None, help="only the first N runs of the spec"
    )
    sweep.add_argument("--save-runs", action="store_true", help="write each run's result folder")
    sweep.add_argument(
        "--in-process",
        action="store_true",
        help="run the project's models in process, without FMI (the same numbers, faster)",
    )
    sweep.set_defaults(func=cmd_sweep)


#: The port of the live view and of ``quadtrack view`` unless told otherwise.
DEFAULT_PORT = 8765


def add_host_option(parser) -> None:
    parser.add_argument(
        "--host", default="127.0.0.1",
        help="the address the page is served on (default 127.0.0.1: this machine only)",
    )  # fmt: skip


def _port(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a port number, got {text!r}") from None
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"expected a port from 0 to 65535, got {value}")
    return value


def add_fmi_option(parser) -> None:
    parser.add_argument(
        "--fmi", type=int, choices=(2, 3), default=2,
        help="the FMI version of the project's models (their builds: build/fmus, build/fmi3)",
    )  # fmt: skip


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error (exit status 2) instead of usage plus error."""

    def error(self, message):
        self.exit(2, f"error: {self.prog}: {message} (see {self.prog} --help)\n")


def _count(minimum: int):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"expected an integer >= {minimum}, got {value}")
        return value

    return parse


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (value > 0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text}")
    return value


def make_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="quadtrack", description=__doc__.splitlines()[0])
    parser.add_argument(
        "--debug", action="store_true", help="on an unexpected error, print the traceback"
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    build = sub.add_parser("build", help="build every FMU (only what changed)")
    build.add_argument("--build-dir", default=None, help="default: build/fmus (FMI 3: build/fmi3)")
    add_fmi_option(build)
    build.add_argument("--force", action="store_true", help="rebuild even if up to date")
    build.set_defaults(func=cmd_build)

    validate = sub.add_parser("validate", help="build, validate and briefly run every FMU")
    validate.add_argument("--build-dir", default=None, help="default: build/fmus or build/fmi3")
    add_fmi_option(validate)
    validate.set_defaults(func=cmd_validate)

    run = sub.add_parser("run", help="run a co-simulation from a YAML config")
    run.add_argument("config", help="YAML config (docs/config.md)")
    run.add_argument("--out", default=None, help="output folder (default: runs/<config name>)")
    run.add_argument(
        "--stop", type=float, default=None,
        help="override experiment.stop [s]; inf: until Ctrl-C (the result streamed only)",
    )  # fmt: skip
    run.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="COMP.VAR=VALUE",
        help="override a parameter or start value (or any dotted key); repeatable",
    )
    run.add_argument("--quiet", action="store_true", help="no progress bar, no warnings")
    run.add_argument(
        "--realtime", type=_positive, nargs="?", const=1.0, default=None, metavar="FACTOR",
        help="keep simulated time at FACTOR x the wall clock (default 1)",
    )  # fmt: skip
    run.add_argument(
        "--live", type=_port, nargs="?", const=DEFAULT_PORT, default=None, metavar="PORT",
        help=f"serve a live view of the run (default port {DEFAULT_PORT}; 0: any free port)",
    )  # fmt: skip
    add_host_option(run)
    add_fmi_option(run)
    run.set_defaults(func=cmd_run)

    view = sub.add_parser("view", help="serve the live view's page over a finished run")
    view.add_argument("dir", help="a folder written by quadtrack run")
    view.add_argument("--port", type=_port, default=DEFAULT_PORT,
                      help=f"default {DEFAULT_PORT}; 0: any free port")  # fmt: skip
    add_host_option(view)
    view.set_defaults(func=cmd_view)

    plot = sub.add_parser("plot", help="redraw the figures and metrics of a run folder")
    plot.add_argument("dir", help="a folder written by quadtrack run")
    plot.set_defaults(func=cmd_plot)

    compare = sub.add_parser("compare", help="overlay runs and print their metrics side by side")
    compare.add_argument("dirs", nargs="+", help="folders written by quadtrack run")
    compare.add_argument("--out", default=None, help="folder for compare.png")
    compare.set_defaults(func=cmd_compare)

    anim = sub.add_parser("animate", help="GIF: top view beside the camera image")
    anim.add_argument("dir", help="a folder written by quadtrack run")
    anim.add_argument("--out", default=None, help="default: DIR/animation.gif")
    anim.add_argument("--fps", type=_count(1), default=10, help="frames per second of the GIF")
    anim.add_argument(
        "--speed", type=_positive, default=4.0, help="simulated seconds per second of GIF"
    )
    anim.set_defaults(func=cmd_animate)

    info = sub.add_parser("info", help="print an FMU's variables")
    info.add_argument("fmu", help="a project model name (e.g. Quadrotor) or a path to an .fmu")
    add_fmi_option(info)
    info.set_defaults(func=cmd_info)
    add_interop_commands(sub)
    add_sweep_command(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command ``argv``; return its exit status."""
    return _main(argv)


def _main(argv: list[str] | None) -> int:
    """Every failure becomes one line on stderr and the documented status: 2 for bad input
    (the project's ConfigError), 1 for a failed run or any other error (its cause with
    ``--debug``), 130/143 for SIGINT/SIGTERM."""
    from orchestrator.engine.signals import stop_signals

    parser = make_parser()
    args = parser.parse_args(argv)
    try:
        with stop_signals():
            return args.func(args)
    except CosimError as error:
        for line in str(error).splitlines() or [type(error).__name__]:
            print(f"error: {line}", file=sys.stderr)
        return error.exit_status
    except KeyboardInterrupt as error:
        print(f"{error or 'interrupted'}", file=sys.stderr)
        return getattr(error, "exit_status", 130)
    except BrokenPipeError:  # the reader of our output went away (quadtrack info X | head)
        silence_stdout()
        return 141  # 128 + SIGPIPE, what a shell reports for a closed pipe
    except Exception as error:  # noqa: BLE001 - the last resort: one line, never a traceback
        if args.debug:
            import traceback

            traceback.print_exc()
        print(f"error: {describe_error(error)}{_debug_hint(error)}", file=sys.stderr)
        return 1


def _debug_hint(error: BaseException) -> str:
    """How to see the traceback of an unexpected error (not of a file's or memory's)."""
    if isinstance(error, MemoryError) or (isinstance(error, OSError) and error.strerror):
        return ""
    return " (quadtrack --debug ... prints the traceback)"


if __name__ == "__main__":
    sys.exit(main())
