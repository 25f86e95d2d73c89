"""quadtrack's co-simulation master: config -> resolved system -> algorithm -> observers.

``run(config, **overrides)`` is the entry point (see :mod:`orchestrator.run`); ``load`` checks
a config without running it.
"""

from .config import load
from .run import run, simulate

__all__ = ["load", "run", "simulate"]
