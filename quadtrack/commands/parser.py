"""The ``quadtrack`` command line, built in one place from the groups of sub-commands."""

from __future__ import annotations

from . import campaign, fmus, interop, outputs, run
from .options import Parser, add_log_options

#: The groups in the order ``quadtrack --help`` lists their commands.
GROUPS = (fmus, run, outputs, interop, campaign)

DESCRIPTION = """\
FMI 2.0 / 3.0 co-simulation of a quadcopter searching for and tracking a ground target.
Every failure is one line (error: ...) with exit status 2 for bad input, 1 for a failed run,
130/143 for Ctrl-C/SIGTERM. 'quadtrack COMMAND --help' gives each command's options,
defaults and examples."""


def make_parser() -> Parser:
    """The parser of every sub-command; ``--debug``, ``-v`` and ``-q`` are taken before the
    sub-command or after it."""
    parser = Parser(prog="quadtrack", description=DESCRIPTION)
    parser.add_argument("--version", action="version", version=version_line())
    add_log_options(parser, top=True)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser,
                                metavar="COMMAND")  # fmt: skip
    for group in GROUPS:
        group.add_commands(sub)
    for command in sub.choices.values():
        add_log_options(command, top=False)
    return parser


def version_line() -> str:
    """``quadtrack X.Y.Z`` (the installed distribution's, else the source tree's), with the
    versions of Python and fmpy underneath it."""
    import platform
    from importlib import metadata

    try:
        ours = metadata.version("quadtrack")
    except metadata.PackageNotFoundError:  # run from a source tree that is not installed
        ours = "(not installed)"
    try:
        fmpy = metadata.version("fmpy")
    except metadata.PackageNotFoundError:
        fmpy = "missing"
    return f"quadtrack {ours} (Python {platform.python_version()}, fmpy {fmpy})"
