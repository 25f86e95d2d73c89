"""The ``quadtrack`` command: its entry point and failure protocol. Each sub-command is a
small function over the Python API in :mod:`quadtrack.commands`, whose parser
(:func:`make_parser`) is built in :mod:`quadtrack.commands.parser`.

Errors the user can act on are printed as one line (``error: ...``) with the exit status of
their class (2 for bad input, 1 for a failed run); never a traceback.
"""

from __future__ import annotations

import sys
import warnings

from orchestrator.errors import CosimError, describe_error, silence_stdout

from .commands.parser import make_parser

__all__ = ["main", "make_parser"]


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
        with stop_signals(), warnings.catch_warnings():
            warnings.showwarning = _one_line_warning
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


def _one_line_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """A Python warning that still reaches the command (the outputs silence numpy's and
    matplotlib's): one ``warning:`` line, without the source line Python would show."""
    text = " ".join(str(message).split())
    print(f"warning: {text} ({category.__name__})", file=sys.stderr)


def _debug_hint(error: BaseException) -> str:
    """How to see the traceback of an unexpected error (not of a file's or memory's)."""
    if isinstance(error, MemoryError) or (isinstance(error, OSError) and error.strerror):
        return ""
    return " (quadtrack --debug ... prints the traceback)"


if __name__ == "__main__":
    sys.exit(main())
