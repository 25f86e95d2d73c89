"""``quadtrack run`` and ``quadtrack view``. A run with its progress bar, and on request
real-time pacing (``--realtime [FACTOR]``, :class:`orchestrator.engine.pacing.RealTime`) and
the live view (``--live [PORT]``, :mod:`quadtrack.live`), whose address is the first line of output.

A run without an end (``--stop inf``) goes on until Ctrl-C, which ends it as any run is
ended (exit status 130, ``result.csv`` and ``run.json`` kept) and then writes the mission's
metrics and figures from the streamed rows (:func:`orchestrator.simulation.simulate`).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from orchestrator.engine.formats import FORMATS
from orchestrator.errors import CosimError

from .options import (
    DEFAULT_PORT,
    add_fmi_option,
    add_host_option,
    add_overrides,
    examples,
    port,
    positive,
)

#: What installs the packages of every ``--format`` (pyproject.toml's extra).
FORMATS_EXTRA = "quadtrack[formats]"
#: Wall seconds between two lines saying that a paced run is behind.
BEHIND_LINES = 5.0
#: Simulated seconds of rows a paced run streams to result.csv at once.
PACED_BLOCK = 0.1


class Terminal:
    """The run's progress bar (tqdm on stderr) and the lines it prints around it."""

    def __init__(self, exp, quiet: bool):
        self.exp = exp
        self.bar = None
        self.started = time.perf_counter()
        self.behind = ""
        self.said = -BEHIND_LINES
        if quiet:
            return
        from tqdm import tqdm

        total = None if exp.endless else round(exp.stop - exp.start, 9)
        shape = "{n:.3f}/{total:.3f} s [{elapsed}<{remaining}{postfix}]"
        if total is None:
            shape = "{n:.3f} s [{elapsed}{postfix}]"
        self.bar = tqdm(total=total, unit="s", unit_scale=False, desc="simulated",
                        bar_format="{l_bar}{bar}| " + shape)  # fmt: skip

    def progress(self, tick: int) -> None:
        bar = self.bar
        bar.n = round(tick * self.exp.step, 9)
        wall = time.perf_counter() - self.started
        rtf = f"RTF {bar.n / wall:.2f}" if wall > 0 else ""
        bar.set_postfix_str(rtf + self.behind, refresh=False)
        bar.refresh()

    def on_behind(self, state: dict) -> None:
        """The pacing's news (RealTime.on_behind): in the bar, and a line now and then."""
        self.behind = f", {state['lag']:.2f} s behind" if state["behind"] else ""
        now = time.perf_counter()
        if state["behind"] and now - self.said >= BEHIND_LINES:
            self.said = now
            self.say(f"real time: {state['lag']:.3f} s behind at t = {state['at']:.2f} s")

    def say(self, line: str) -> None:
        if self.bar is not None:
            self.bar.write(line, file=sys.stderr)
        else:
            print(line, file=sys.stderr)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def pacing_line(summary: dict) -> str:
    """One line of what the pacing reported (run.json ``realtime``)."""
    head = f"real time x{summary['factor']:g}: "
    if summary["kept_up"]:
        return head + f"kept up (within {summary['tolerance'] * 1000:.0f} ms)"
    at = summary["max_lag_at"]
    return head + (
        f"behind {summary['episodes_behind']} time(s), {summary['seconds_behind']:.2f} s in "
        f"all (longest {summary['longest_behind']:.2f} s), at most {summary['max_lag']:.3f} s "
        f"behind (at t = {at:.2f} s)"
    )


def default_out(config) -> Path:
    """``runs/<name>`` of a YAML config, ``runs/<name>_ssp`` of an SSP (``paper.ssp`` exported
    from ``paper.yaml`` must not write over the YAML run's folder)."""
    path = Path(config)
    if path.suffix.lower() in (".yaml", ".yml"):
        return Path("runs") / path.stem
    return Path("runs") / f"{path.stem}_{path.suffix.lstrip('.').lower() or 'config'}"


def cmd_run(args) -> int:
    from orchestrator.engine.formats import check_formats

    from ..project import load

    check_formats(args.format, FORMATS_EXTRA)  # a missing package is said now, not after
    sets = list(args.set)
    if args.record:
        sets.append(record_override(args, load))
    system = load(args.config, sets, args.fmi, stop=args.stop)
    out = Path(args.out) if args.out else default_out(args.config)
    exp = system.experiment
    manipulators, observers = [], []
    live = None
    if args.live is not None:
        from ..live.launch import LiveServer

        live = LiveServer.start(system, args.config, out, host=args.host, port=args.live)
        print(f"live view: {live.url}", flush=True)  # the first line of output
        if args.host not in ("127.0.0.1", "localhost", "::1"):
            print(f"warning: the live view listens on {args.host}: anyone who reaches this "
                  "machine can watch and pause the run", file=sys.stderr)  # fmt: skip
    try:
        if args.verbose and not args.quiet:
            for line in loaded_lines(system, args.config, out, args.verbose):
                print(line, file=sys.stderr)
        if not args.quiet:
            for warning in system.warnings:
                print(f"warning: {warning}", file=sys.stderr)
        terminal = Terminal(exp, args.quiet)
        pacer = None
        if args.realtime is not None:
            from orchestrator.engine.pacing import RealTime

            pacer = RealTime(args.realtime, on_behind=terminal.on_behind)
            manipulators.append(pacer)
        if live is not None:
            observers.append(live.feed(pacer))
        return _run(system, out, terminal, observers, manipulators, args.quiet, args.format)
    finally:
        if live is not None:
            live.close()


def record_override(args, load) -> str:
    """The ``--set record.variables=[...]`` of ``--record`` patterns; a config with a
    mission also records the columns its metrics and figures read."""
    import json

    patterns = list(dict.fromkeys(args.record))
    spec = load(args.config, args.set, args.fmi, stop=args.stop).sections.get("mission")
    if spec is not None:
        from ..mission.outputs import SECTION

        patterns += [c for c in SECTION.columns(spec) if c not in patterns]
    return f"record.variables={json.dumps(patterns)}"


def loaded_lines(system, config, out: Path, verbose: int) -> list[str]:
    """What ``-v`` says before a run: the experiment, each component's FMU and FMI version,
    where the result goes; ``-vv`` adds the recorded variables."""
    exp = system.experiment
    lines = [f"loaded {config}: {len(system.components)} components, {exp.algorithm}, "
             f"step {exp.step:g} s, from {exp.start:g} s to {exp.stop:g} s"]  # fmt: skip
    for comp in system.components:
        fmi = getattr(comp.description, "fmiVersion", "?")
        lines.append(f"  {comp.name}: {comp.fmu} (FMI {fmi})")
    every = system.record_every * exp.step
    lines.append(f"recording {len(system.record)} variables every {every:g} s to "
                 f"{out}/result.csv")  # fmt: skip
    if verbose > 1:
        lines += [f"  {v.component}.{v.name} [{v.type}]" for v in system.record]
    return lines


def _run(system, out: Path, terminal: Terminal, observers, manipulators, quiet: bool,
         formats=()) -> int:  # fmt: skip
    from orchestrator.engine.pacing import RealTime

    from ..project import simulate

    def hard_exit(status: int, message: str, outputs=None) -> None:  # from a daemon thread
        # the main thread is stuck in an FMU's native code: say what happened and what was
        # written, then end the process from here (orchestrator.engine.signals.end_process)
        from orchestrator.engine.signals import end_process

        print(f"error: {message}", file=sys.stderr)
        print(written_note(out, outputs), file=sys.stderr)
        end_process(status)

    progress = None if terminal.bar is None else terminal.progress
    # a paced run writes its rows in blocks of 0.1 s: each write a short pause of the loop
    block = PACED_BLOCK if any(isinstance(m, RealTime) for m in manipulators) else 1.0
    try:
        _result, info = simulate(system, out=out, progress=progress, hard_exit=hard_exit,
                                 observers=observers, manipulators=manipulators,
                                 block=block)  # fmt: skip
    except KeyboardInterrupt as error:  # SIGINT 130, SIGTERM 143 (orchestrator.errors)
        terminal.close()
        outputs = getattr(error, "outputs", None)
        _pacing(getattr(error, "info", None), quiet)
        note = written_note(out, outputs)
        print(f"{error or 'interrupted'}" + (f"; {note}" if note else ""), file=sys.stderr)
        _notes(outputs, system, out)
        return getattr(error, "exit_status", 130)
    except CosimError as error:
        terminal.close()
        note = written_note(out, getattr(error, "outputs", None))
        if note:
            print(note, file=sys.stderr)
        raise
    terminal.close()
    _notes(info.get("outputs"), system, out)
    from orchestrator.engine.formats import write_formats

    for path in write_formats(out / "result.csv", formats, FORMATS_EXTRA):
        if not quiet:
            print(f"{path}: written", file=sys.stderr)
    if not quiet:
        _pacing(info, quiet)
        rtf = info.get("real_time_factor") or 0.0
        print(f"{out}/result.csv: {info['wall_time']:.2f} s wall, real-time factor {rtf:.2f}")
    return 0


def _pacing(info, quiet: bool) -> None:
    if not quiet and isinstance(info, dict) and info.get("realtime"):
        print(pacing_line(info["realtime"]), file=sys.stderr)


def _notes(outputs, system, out: Path) -> None:
    """What the sections said they did not write (a streaming-only run's figures)."""
    for note in (outputs or {}).get("notes") or ():
        print(f"note: {note}", file=sys.stderr)


def written_note(out, outputs: dict | None) -> str:
    """What a run that did not complete left in ``out`` (``simulate``'s ``outputs``)."""
    if outputs is None:
        return ""
    rows = outputs.get("result.csv")
    files = ([f"result.csv ({rows} rows)"] if rows is not None else []) + (
        ["run.json"] if outputs.get("run.json") else []
    )
    if not files:
        return f"nothing was written to {out}"
    return f"partial result written to {out}: {', '.join(files)}"


def cmd_view(args) -> int:
    from ..live.launch import serve_run

    return serve_run(args.dir, host=args.host, port=args.port)


def add_commands(sub) -> None:
    run = sub.add_parser(
        "run", help="run a co-simulation from a YAML config (or an SSP)",
        epilog=examples("quadtrack run configs/paper.yaml",
                        "quadtrack run configs/paper.yaml --stop 30 --set uav.m=0.7 --out runs/m07",
                        "quadtrack run configs/paper.yaml --realtime --live",
                        "quadtrack run configs/paper.yaml --record 'uav.*' --format mat",
                        "quadtrack run paper.ssp -v"),
    )  # fmt: skip
    run.add_argument("config", help="YAML config (docs/config.md) or an .ssp")
    run.add_argument("--out", default=None, help="output folder (default: runs/<config name>)")
    add_overrides(run, "override experiment.stop [s]; inf: until Ctrl-C (the result streamed "
                  "only)")  # fmt: skip
    run.add_argument(
        "--realtime", type=positive, nargs="?", const=1.0, default=None, metavar="FACTOR",
        help="keep simulated time at FACTOR x the wall clock (default when given: 1)",
    )  # fmt: skip
    run.add_argument(
        "--live", type=port, nargs="?", const=DEFAULT_PORT, default=None, metavar="PORT",
        help=f"serve a live view of the run (default port {DEFAULT_PORT}; 0: any free port)",
    )  # fmt: skip
    run.add_argument(
        "--record", action="append", default=[], metavar="PATTERN",
        help="record only these variables (comp.var globs, repeatable; a mission's own "
        "columns are kept): record.variables of the config",
    )  # fmt: skip
    run.add_argument(
        "--format", action="append", default=[], choices=sorted(FORMATS), metavar="FORMAT",
        help="also write the result as result.mat (MATLAB) or result.parquet (repeatable; "
        "result.csv is always written)",
    )  # fmt: skip
    add_host_option(run)
    add_fmi_option(run)
    run.set_defaults(func=cmd_run)

    view = sub.add_parser("view", help="serve the live view's page over a finished run",
                          epilog=examples("quadtrack view runs/paper --port 0"))
    view.add_argument("dir", help="a folder written by quadtrack run")
    view.add_argument("--port", type=port, default=DEFAULT_PORT,
                      help=f"default {DEFAULT_PORT}; 0: any free port")  # fmt: skip
    add_host_option(view)
    view.set_defaults(func=cmd_view)
