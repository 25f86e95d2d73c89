"""What the sub-commands share: the one-line-error parser, the value types of options
(counts, positive numbers, ports) and the options several commands take (``--fmi``,
``--set``, ``--stop``, ``--host``, the log levels)."""

from __future__ import annotations

import argparse

#: The port of the live view and of ``quadtrack view`` unless told otherwise.
DEFAULT_PORT = 8765


class Parser(argparse.ArgumentParser):
    """argparse with a one-line error (exit status 2) instead of usage plus error, and the
    defaults and examples of each command shown in its ``--help``."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message):
        self.exit(2, f"error: {self.prog}: {message} (see {self.prog} --help)\n")


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Each option's default after its help (unless the help says it already), and the
    description and examples as written, line by line."""

    def _get_help_string(self, action):
        text = action.help or ""
        default = action.default
        if ("default" in text or default in (None, False, [], argparse.SUPPRESS)
                or action.option_strings == [] or action.nargs == 0):  # fmt: skip
            return text
        return f"{text} (default: {default})"


def examples(*lines: str) -> str:
    """An epilog of example command lines, one per line."""
    return "examples:\n" + "\n".join(f"  {line}" for line in lines)


def add_log_options(parser, top: bool) -> None:
    """``--debug``, ``-v``/``--verbose`` and ``-q``/``--quiet``, before the sub-command
    (``top``) or after it. After it they default to "not given" (argparse.SUPPRESS) so that
    they never reset what was given before it."""
    unset = {} if top else {"default": argparse.SUPPRESS}
    parser.add_argument("--debug", action="store_true", **unset,
                        help="on an unexpected error, print the traceback too")  # fmt: skip
    counted = {"default": 0} if top else unset
    parser.add_argument("-v", "--verbose", action="count", **counted,
                        help="say what was loaded (-vv: and each recorded variable)")  # fmt: skip
    parser.add_argument("-q", "--quiet", action="store_true", **unset,
                        help="no progress bar, no warnings")  # fmt: skip


def add_fmi_option(parser) -> None:
    parser.add_argument(
        "--fmi", type=int, choices=(2, 3), default=2,
        help="the FMI version of the project's models (their builds: build/fmus, build/fmi3)",
    )  # fmt: skip


def add_host_option(parser) -> None:
    parser.add_argument(
        "--host", default="127.0.0.1",
        help="the address the page is served on (default 127.0.0.1: this machine only)",
    )  # fmt: skip


def add_overrides(parser, stop_help: str = "override experiment.stop [s]") -> None:
    """``--stop T`` and ``--set KEY=VALUE`` (repeatable), as ``run`` takes them."""
    parser.add_argument("--stop", type=float, default=None, help=stop_help)
    parser.add_argument(
        "--set", action="append", default=[], metavar="COMP.VAR=VALUE",
        help="override a parameter or start value (or any dotted key); repeatable",
    )  # fmt: skip


def port(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a port number, got {text!r}") from None
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"expected a port from 0 to 65535, got {value}")
    return value


def count(minimum: int):
    """The type of an integer option of at least ``minimum``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"expected an integer >= {minimum}, got {value}")
        return value

    return parse


def positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (value > 0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text}")
    return value
