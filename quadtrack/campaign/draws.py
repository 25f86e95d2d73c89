"""The ``vary`` entries of a campaign: each one checked into a :class:`Draw`, which draws its
key's value for a run from the run's generator.

Distributions (``dist``): ``uniform`` (``relative``: ``base * (1 + U(-r, r))``,
``plus_minus``: ``base + U(-d, d)``, or ``low``/``high``: ``U(low, high)``), ``normal``
(``relative``: ``base * (1 + r N(0, 1))``, or ``mean`` (default the base value) + ``sigma``
``N(0, 1)``; clipped to ``low``/``high`` when given), ``choice`` (one of ``values``, equally
likely) and ``integers`` (uniform on ``low..high``, both included). The base value is the one
the base config gives after the campaign's fixed ``set``. A drawn Real is rounded to
:data:`SIGNIFICANT` significant digits; a draw of an FMI Integer is rounded to an integer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from orchestrator.problems import Problems

DISTRIBUTIONS = ("uniform", "normal", "choice", "integers")
DRAW_KEYS = ("dist", "relative", "plus_minus", "low", "high", "mean", "sigma", "values")
# The keys each distribution reads (besides ``dist``).
DRAW_ARGUMENTS = {
    "uniform": ("relative", "plus_minus", "low", "high"),
    "normal": ("relative", "mean", "sigma", "low", "high"),
    "choice": ("values",),
    "integers": ("low", "high"),
}
SIGNIFICANT = 6  # digits kept of a drawn Real


@dataclass
class Draw:
    """One ``vary`` entry: how to draw ``key`` from a run's generator."""

    key: str
    dist: str
    relative: float | None = None
    plus_minus: float | None = None
    low: float | None = None
    high: float | None = None
    mean: float | None = None
    sigma: float | None = None
    values: list | None = None
    base: Any = None  # the base value (after the campaign's fixed ``set``)
    integer: bool = False  # an FMI Integer: the draw is rounded

    def sample(self, rng: np.random.Generator):
        """This entry's value for one run, drawn from the run's generator ``rng``."""
        if self.dist == "choice":
            return self.values[int(rng.integers(len(self.values)))]
        if self.dist == "integers":
            return int(rng.integers(int(self.low), int(self.high) + 1))
        if self.dist == "uniform":
            if self.relative is not None:
                value = self.base * (1.0 + rng.uniform(-self.relative, self.relative))
            elif self.plus_minus is not None:
                value = self.base + rng.uniform(-self.plus_minus, self.plus_minus)
            else:
                value = rng.uniform(self.low, self.high)
        else:  # normal
            if self.relative is not None:
                value = self.base * (1.0 + self.relative * rng.standard_normal())
            else:
                mean = self.base if self.mean is None else self.mean
                value = mean + self.sigma * rng.standard_normal()
            if self.low is not None or self.high is not None:
                value = float(np.clip(value, self.low, self.high))
        if self.integer:
            return int(round(value))
        return round_significant(float(value))


def round_significant(value: float) -> float:
    """``value`` rounded to :data:`SIGNIFICANT` significant digits (non-finite: unchanged)."""
    return float(f"{value:.{SIGNIFICANT}g}") if math.isfinite(value) else value


def check_draw(problems: Problems, key: str, raw) -> Draw | None:
    """The :class:`Draw` of the ``vary`` entry ``key: raw`` (None if it cannot be drawn)."""
    path = ("vary", key)
    if not isinstance(raw, dict):
        problems.add(
            path, f"expected a mapping like {{dist: uniform, relative: 0.15}}, got {raw!r}"
        )
        return None
    problems.keys(raw, DRAW_KEYS, path)
    dist = raw.get("dist")
    if dist not in DISTRIBUTIONS:
        problems.add((*path, "dist"), f"expected one of {', '.join(DISTRIBUTIONS)}, got {dist!r}")
        return None
    draw = Draw(key=key, dist=dist)
    allowed = DRAW_ARGUMENTS[dist]
    for name in raw:
        if name in DRAW_KEYS and name not in ("dist", *allowed):
            problems.add((*path, name), f"not used by dist {dist} (expected {', '.join(allowed)})")
    read = problems.integer if dist == "integers" else problems.number
    for name in ("relative", "plus_minus", "low", "high", "mean", "sigma"):
        if name in raw:
            value = read(raw, name, path)
            if value is not None and name in ("relative", "plus_minus", "sigma") and value < 0:
                problems.add((*path, name), f"expected a number >= 0, got {raw[name]!r}")
            setattr(draw, name, value)
    if dist == "choice":
        values = raw.get("values")
        if not isinstance(values, list) or not values:
            problems.add((*path, "values"), f"expected a non-empty list, got {values!r}")
            return None
        draw.values = values
    elif dist == "uniform":
        given = [n for n in ("relative", "plus_minus") if n in raw] + (
            ["low/high"] if "low" in raw or "high" in raw else []
        )
        if len(given) != 1:
            problems.add(path, "expected exactly one of relative, plus_minus or low and high")
            return None
    elif dist == "normal":
        if ("relative" in raw) == ("sigma" in raw):
            problems.add(path, "expected exactly one of relative or sigma (with mean, optional)")
            return None
        if "relative" in raw and "mean" in raw:
            problems.add((*path, "mean"), "not used with relative (the mean is the base value)")
    if dist == "integers" or (
        dist == "uniform" and "relative" not in raw and "plus_minus" not in raw
    ):
        if draw.low is None or draw.high is None:
            problems.add(path, "expected both low and high (numbers)")
            return None
    if draw.low is not None and draw.high is not None and draw.low > draw.high:
        problems.add((*path, "low"), f"expected low <= high, got {raw['low']!r} > {raw['high']!r}")
    return draw
