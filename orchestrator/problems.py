"""One collector of input problems, shared by the config, the SSP reader and campaign specs.

Every problem is one line, ``<file>: <key path>: <what was expected>`` (fmpy's
``ValidationError(problems)``: all of them at once, not the first only). Control characters
in a key or value are written escaped, so that a problem never spans two lines.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable

from .errors import ValidationError


def close(word, choices) -> str:
    """`` (did you mean X?)`` for the closest of ``choices``, or ``""``."""
    found = difflib.get_close_matches(str(word), [str(c) for c in choices], n=1, cutoff=0.6)
    return f" (did you mean {found[0]}?)" if found else ""


def printable(text) -> str:
    """``text`` with control characters escaped (a message is always one line)."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(text))


def brief(value, limit: int = 60) -> str:
    """``repr(value)``, cut in the middle when longer than ``limit`` (a number of 400
    digits, a long text): a message stays one readable line."""
    text = repr(value)
    if len(text) <= limit:
        return text
    return f"{text[: limit // 2]}...{text[-10:]} ({len(text)} characters)"


def finite(value) -> bool:
    """Whether the number ``value`` is a finite double (an int of 400 digits is not)."""
    try:
        return math.isfinite(value)
    except OverflowError:
        return False


def number_hint(value) -> str:
    """A hint for text that Python reads as a number and YAML 1.2 does not (``1_000``,
    ``inf``, ``nan``: YAML writes ``1000``, ``.inf``, ``.nan``)."""
    if isinstance(value, str):
        try:
            float(value)
        except ValueError:
            return ""
        return (f" (YAML reads {value} as text: write a plain number such as 1000, 0.7, 7e-1 "
                "or .inf)")  # fmt: skip
    return ""


class Problems:
    """Problems found in one input, each tied to a key path.

    ``source`` is the file name, or a function of the key path (a tuple of strings) that
    returns the file which set that key (configs merge several files).
    """

    def __init__(self, source: str | Callable[[tuple], str], display=None):
        self.source = source if callable(source) else (lambda _path, s=source: s)
        self.display = display or (lambda path: path)  # the key path as its file wrote it
        self.problems: list[str] = []
        self.warnings: list[str] = []

    def add(self, path: tuple | str, message: str) -> None:
        path = tuple(str(p) for p in path) if isinstance(path, tuple) else (path,)
        shown = ".".join(self.display(path))
        self.problems.append(printable(f"{self.source(path)}: {shown}: {message}"))

    def warn(self, message: str) -> None:
        self.warnings.append(printable(message))

    def raise_if_any(self) -> None:
        if self.problems:
            raise ValidationError(self.problems)

    # -- typed reads: a value, or None with the problem recorded -----------------------------

    def keys(self, data, allowed, path: tuple) -> dict:
        """``data`` as a mapping whose keys are all in ``allowed`` (``{}`` if None)."""
        if data is None:
            return {}
        if not isinstance(data, dict):
            self.add(path, f"expected a mapping, got {type(data).__name__}")
            return {}
        for key in data:
            if key not in allowed:
                self.add((*path, str(key)), f"unknown key{close(key, allowed)}")
        return data

    def number(self, data, key, path: tuple, default=None, positive=False,
               maximum=None) -> float | None:  # fmt: skip
        value = data.get(key, default)
        if value is None:
            self.add((*path, key), "expected a number (required)")
            return None
        if isinstance(value, bool) or not isinstance(value, int | float):
            self.add((*path, key), f"expected a number, got {brief(value)}{number_hint(value)}")
            return None
        if not finite(value):
            self.add((*path, key), f"expected a finite number, got {brief(value)}")
            return None
        if positive and value <= 0:
            self.add((*path, key), f"expected a number > 0, got {value!r}")
            return None
        if maximum is not None and value > maximum:
            self.add((*path, key), f"expected a number <= {maximum:g}, got {value!r}")
            return None
        return float(value)

    def integer(self, data, key, path: tuple, default=None, minimum=None) -> int | None:
        value = data.get(key, default)
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if isinstance(value, bool) or not isinstance(value, int):
            self.add((*path, key), f"expected an integer, got {brief(value)}")
            return None
        if minimum is not None and value < minimum:
            what = "a positive integer" if minimum == 1 else f"an integer >= {minimum}"
            self.add((*path, key), f"expected {what}, got {brief(value)}")
            return None
        return value

    def boolean(self, data, key, path: tuple, default=None) -> bool | None:
        value = data.get(key, default)
        if not isinstance(value, bool):
            self.add((*path, key), f"expected true or false, got {brief(value)}")
            return None
        return value
