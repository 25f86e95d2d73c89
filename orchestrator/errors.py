"""One error hierarchy (libcosim's single error type with its causes, fmpy's messages).

Every message is one line naming the file, key, component, variable and time where known.
A command line prints ``error: <message>`` and exits with :data:`CosimError.exit_status`.
"""

from __future__ import annotations

import sys


class CosimError(Exception):
    """Base class: a problem the user can act on, reported as one line."""

    exit_status = 1


class ConfigError(CosimError):
    """The config, SSP or FMU given does not describe a valid system (found before any FMU
    is instantiated)."""

    exit_status = 2


class ValidationError(ConfigError):
    """Every problem found in a config at once (fmpy's ``ValidationError(problems)``).

    ``str()`` gives one problem per line: ``<file>: <key path>: <what was expected>``.
    """

    def __init__(self, problems: list[str]):
        super().__init__("\n".join(problems))
        self.problems = list(problems)


class FmuError(ConfigError):
    """A file that is not a usable FMI 2.0 co-simulation FMU, or an unsafe archive."""


class SimulationError(CosimError):
    """The co-simulation failed while running; ``time`` is the simulated time [s]."""

    def __init__(self, message: str, time: float | None = None):
        super().__init__(message if time is None else f"{message} (at t = {time:.6g} s)")
        self.time = time


class InitializationError(SimulationError):
    """Connected values did not settle in initialization mode within the iteration limit."""


class SlaveError(SimulationError):
    """An FMI call on one component failed or returned a non-OK status."""

    def __init__(
        self,
        component: str,
        function: str,
        status: int | None,
        detail: str = "",
        time: float | None = None,
    ):
        labels = {1: "warning", 2: "discard", 3: "error", 4: "fatal"}
        label = labels.get(status, "failed")
        message = f"component {component}: {function} returned {label}"
        if detail:
            message += f": {detail}"
        super().__init__(message, time)
        self.component = component
        self.function = function
        self.status = status
        self.detail = detail


class WriteError(CosimError):
    """An output file could not be written: ``<file>: cannot write: <OS reason>``."""

    def __init__(self, path, error: OSError, what: str = "cannot write"):
        reason = error.strerror or str(error)
        super().__init__(f"{path}: {what}: {reason}")
        self.path = path
        self.errno = error.errno


class OutputError(SimulationError):
    """An FMU produced a NaN or infinite output."""

    def __init__(self, component: str, variable: str, value: float, time: float, when=""):
        after = f" {when}" if when else ""
        super().__init__(f"component {component}: output {variable} is {value!r}{after}", time)
        self.component = component
        self.variable = variable


class Interrupted(KeyboardInterrupt):
    """A run stopped by a signal (SIGINT: Ctrl-C, SIGTERM); what was recorded is kept.

    ``exit_status`` is the shell's 128 + signal number: 130 for SIGINT, 143 for SIGTERM."""

    def __init__(self, signum: int = 2):
        import signal

        self.signum = int(signum)
        self.exit_status = 128 + self.signum
        super().__init__(f"interrupted by {signal.Signals(self.signum).name}")


def one_line(text) -> str:
    """``text`` with every run of whitespace (newlines too) as one space."""
    return " ".join(str(text).split())


def describe_error(error: BaseException) -> str:
    """One line for an unexpected error: a file and the OS's reason, or the error's type and
    text (a command line may add how to see the traceback)."""
    if isinstance(error, OSError) and error.strerror:
        where = error.filename if error.filename is not None else type(error).__name__
        target = f" -> {error.filename2}" if getattr(error, "filename2", None) else ""
        return one_line(f"{where}{target}: {error.strerror}")
    if isinstance(error, MemoryError):
        return "out of memory (a smaller experiment, record interval or fewer runs)"
    text = one_line(error) or "(no message)"
    return f"{type(error).__name__}: {text}"


def silence_stdout() -> None:
    """Point stdout at /dev/null (its reader is gone: nothing more may be printed)."""
    import os

    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (OSError, ValueError):
        pass
