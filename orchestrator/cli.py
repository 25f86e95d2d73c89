"""The ``quadtrack`` command line. Each sub-command is a small function over the Python API.

Errors the user can act on are printed as one line (``error: ...``) with the exit status of
their class (2 for bad input, 1 for a failed run); never a traceback.
"""

from __future__ import annotations

import argparse
import sys
import time

from .errors import QuadtrackError


def cmd_build(args) -> int:
    from fmus.build import build_all

    for result in build_all(args.build_dir, force=args.force):
        state = "built" if result.rebuilt else "up to date"
        print(f"{result.model_name:24s} {state:11s} {result.path}")
    return 0


def validate_fmus(build_dir=None, run_seconds: float = 0.1) -> list[dict]:
    """Build every FMU, validate its model description with fmpy and run it alone briefly."""
    from fmpy.validation import validate_fmu

    from fmus.build import build_all

    from .single import simulate_single

    rows = []
    for result in build_all(build_dir):
        problems = validate_fmu(str(result.path))
        started = time.perf_counter()
        try:
            simulate_single(result.path, stop_time=run_seconds, step=1e-3, outputs=[])
            run = "ok"
        except QuadtrackError as error:
            run = f"failed: {error}"
        rows.append(
            {
                "model": result.model_name,
                "problems": problems,
                "run": run,
                "seconds": time.perf_counter() - started,
                "path": str(result.path),
            }
        )
    return rows


def cmd_validate(args) -> int:
    rows = validate_fmus(args.build_dir)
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
    print(f"{len(rows) - len(failed)} of {len(rows)} FMUs valid")
    return 1 if failed else 0


def make_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="quadtrack", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    build = sub.add_parser("build", help="build every FMU (only what changed)")
    build.add_argument("--build-dir", default=None, help="default: build/fmus")
    build.add_argument("--force", action="store_true", help="rebuild even if up to date")
    build.set_defaults(func=cmd_build)

    validate = sub.add_parser("validate", help="build, validate and briefly run every FMU")
    validate.add_argument("--build-dir", default=None, help="default: build/fmus")
    validate.set_defaults(func=cmd_validate)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = make_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except QuadtrackError as error:
        print(f"error: {error}", file=sys.stderr)
        return error.exit_status
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
