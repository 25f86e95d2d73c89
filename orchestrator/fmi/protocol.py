"""The failure protocol every slave follows, an FMU's (:class:`orchestrator.fmi.slave.Slave`)
or an in-process model's (:class:`orchestrator.fmi.model_slave.ModelSlave`).

A call returns an FMI status (the same numbers in FMI 2.0 and 3.0: 0 ok, 1 warning,
2 discard, 3 error, 4 fatal). Anything worse than a warning becomes a :class:`SlaveError`
that names the component, the function of the slave's own FMI version (from its
:class:`orchestrator.fmi.versions.FmiVersion`), the status, the last error messages the
instance logged (its warnings when it logged no error) and the simulated time. After a fatal
status the instance is *dead*: nothing more is called on it, not even ``terminate`` or
``free``.
"""

from __future__ import annotations

from ..errors import SlaveError, one_line
from .versions import FmiVersion

OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4


class Instance:
    """What the master knows of one component's instance, whatever runs it.

    ``name``: the component; ``fmi``: its FMI version's row; ``messages``: ``(status,
    text)`` as the instance logged them; ``dead``: a fatal status was returned;
    ``instantiated``: it exists and must be freed; ``now``: the simulated time named in
    errors of lifecycle calls (the execution sets it)."""

    def __init__(self, name: str, fmi: FmiVersion):
        self.name = name
        self.fmi = fmi
        self.messages: list[tuple[int, str]] = []
        self.dead = False
        self.instantiated = False
        self.now: float | None = None

    def log(self, *arguments) -> None:
        """The log callback of both FMI versions: ``(..., status, category, message)``."""
        status, message = arguments[-3], arguments[-1]
        text = message.decode("utf-8", "replace") if isinstance(message, bytes) else message
        self.messages.append((int(status), text or ""))

    def errors(self) -> str:
        """The last error messages logged (or its warnings, if no error), on one line."""
        errors = [m for s, m in self.messages if s >= ERROR]
        chosen = errors[-3:] or [m for s, m in self.messages if s >= WARNING][-3:]
        return one_line("; ".join(chosen))

    def failure(self, function: str, status: int | None, time: float | None = None,
                detail: str | None = None) -> SlaveError:  # fmt: skip
        """The error of ``function`` returning ``status`` (fatal marks the instance dead)."""
        if status == FATAL:
            self.dead = True
        return SlaveError(self.name, function, status, self.errors() if detail is None
                          else detail, time)  # fmt: skip

    def check(self, function: str, status: int, time: float | None = None) -> None:
        """Raise the :meth:`failure` of a status worse than warning."""
        if status > WARNING:
            raise self.failure(function, status, time)
