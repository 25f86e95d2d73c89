"""The FMI 2.0 and 3.0 variable types the master handles, in one table.

For each type: its family (what it connects with: ``Real``, ``Integer``, ``Boolean``,
``String``), its Python type, its numpy dtype in results, its format in ``result.csv`` and,
for the integers, its range; for each FMI version (:data:`CALLS`), the ctypes type and the X of
the batched ``fmi2GetX``/``fmi3GetX`` calls of each type it has (an FMI 2.0 Enumeration is read
as an Integer, an FMI 3.0 one as an Int64). The type names are fmpy's: FMI 2.0's ``Real`` and
``Integer``, FMI 3.0's ``Float64``, ``Float32``, ``Int8`` ... ``UInt64``; ``Boolean``,
``String`` and ``Enumeration`` in both (with different C types: FMI 3.0's Boolean is a C
``bool``). Strings connect and set, but are not recorded (``result.csv`` holds numbers only):
a record pattern leaves them out with a warning. FMI 3.0's Binary and Clock variables are
listed but not supported: any use of one is refused with a one-line problem. Int64 and UInt64
values are recorded through a double (exact up to 2**53).

A connection needs a target type that holds every value of the source type
(:func:`connectable`): a Float32 feeds a Float64 or a Real and not the other way round, an
Int8 feeds an Int32 or an Integer, an Integer (32 bits) no Int16; Real and Float64 are the
same type, and so are Integer and Int32, so that FMI 2.0 and FMI 3.0 components connect.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from fmpy import fmi2, fmi3

from ..problems import brief, number_hint


@dataclass(frozen=True)
class FmiType:
    name: str
    family: str  # Real, Integer, Boolean, String (what it connects with), or Unsupported
    python: type  # the Python type of a value (what a set converts with)
    dtype: type  # the numpy type of its result column
    csv_format: str | None  # its format in result.csv (None: not recorded)
    bounds: tuple[int, int] | None = None  # an integer type's range
    bits: int = 0  # a float type's precision (64, 32)

    @property
    def recorded(self) -> bool:
        return self.csv_format is not None

    @property
    def supported(self) -> bool:
        return self.family != "Unsupported"


def _integer(name: str, bits: int, signed: bool) -> FmiType:
    low, high = (-(2 ** (bits - 1)), 2 ** (bits - 1) - 1) if signed else (0, 2**bits - 1)
    dtype = np.uint64 if (bits, signed) == (64, False) else np.int64
    return FmiType(name, "Integer", int, dtype, "%d", (low, high))


#: The largest finite 32-bit float (FMI 3.0's Float32).
FLOAT32_MAX = float(np.finfo(np.float32).max)
#: The range of an FMI 2.0 Integer (a C int: 32 bits).
INT_MIN, INT_MAX = -(2**31), 2**31 - 1
TYPES: dict[str, FmiType] = {
    "Real": FmiType("Real", "Real", float, np.float64, "%.17g", bits=64),
    "Integer": FmiType("Integer", "Integer", int, np.int64, "%d", (INT_MIN, INT_MAX)),
    "Boolean": FmiType("Boolean", "Boolean", bool, np.bool_, "%d"),
    "Enumeration": FmiType("Enumeration", "Enumeration", int, np.int64, "%d", (INT_MIN, INT_MAX)),
    "String": FmiType("String", "String", str, np.object_, None),
    "Float64": FmiType("Float64", "Real", float, np.float64, "%.17g", bits=64),
    "Float32": FmiType("Float32", "Real", float, np.float64, "%.17g", bits=32),
    **{
        f"{'' if signed else 'U'}Int{bits}": _integer(
            f"{'' if signed else 'U'}Int{bits}", bits, signed
        )
        for bits in (8, 16, 32, 64)
        for signed in (True, False)
    },
    "Binary": FmiType("Binary", "Unsupported", bytes, np.object_, None),
    "Clock": FmiType("Clock", "Unsupported", bool, np.object_, None),
}
NAMES = tuple(TYPES)

#: Per major FMI version: type -> (its ctypes type, the X of the batched fmiNGetX/fmiNSetX).
CALLS: dict[str, dict[str, tuple[type, str]]] = {
    "2": {
        "Real": (fmi2.fmi2Real, "Real"),
        "Integer": (fmi2.fmi2Integer, "Integer"),
        "Boolean": (fmi2.fmi2Boolean, "Boolean"),
        "Enumeration": (fmi2.fmi2Integer, "Integer"),
        "String": (fmi2.fmi2String, "String"),
    },
    "3": {
        "Float64": (fmi3.fmi3Float64, "Float64"),
        "Float32": (fmi3.fmi3Float32, "Float32"),
        **{
            name: (getattr(fmi3, f"fmi3{name}"), name)
            for name in NAMES
            if name.startswith(("Int", "UInt")) and name[-1].isdigit()
        },
        "Boolean": (fmi3.fmi3Boolean, "Boolean"),
        "Enumeration": (fmi3.fmi3Int64, "Int64"),
        "String": (fmi3.fmi3String, "String"),
    },
}


def call(version: str, kind: str) -> tuple[type, str]:
    """``(ctype, X)`` of the batched calls of ``kind`` in FMI ``version`` ("2.0", "3.0"; a
    ValueError if the master cannot get or set it)."""
    try:
        return CALLS[version.split(".")[0]][kind]
    except KeyError:
        raise ValueError(f"FMI {version} variables of type {kind} are not supported") from None


def connectable(source: str, target: str) -> bool:
    """Whether a variable of type ``target`` takes every value of type ``source``."""
    a, b = TYPES.get(source), TYPES.get(target)
    if a is None or b is None or not a.supported or a.family != b.family:
        return False
    if a.family == "Real":
        return a.bits <= b.bits
    if a.family == "Integer":
        return b.bounds[0] <= a.bounds[0] and a.bounds[1] <= b.bounds[1]
    return True


def convert(value, kind: str, items: dict | None = None):
    """``value`` as FMI type ``kind``, or raise ValueError saying what was expected.

    Reals must be finite and integers must fit their type (an FMI 2.0 Integer a C int: a
    larger value would be truncated silently on its way into the FMU). ``items``: an
    Enumeration's item names -> values (a config may name the item)."""
    if kind == "Enumeration" and isinstance(value, str) and items:
        if value not in items:
            raise ValueError(f"expected one of the items {', '.join(items)}, got {brief(value)}")
        return items[value]
    if kind == "Enumeration" and items and not isinstance(value, bool) and value in items.values():
        return int(value)
    if kind == "Enumeration" and items and isinstance(value, int | float):
        named = ", ".join(f"{name} ({number})" for name, number in items.items())
        raise ValueError(f"expected an item of the Enumeration: {named}; got {brief(value)}")
    info = TYPES.get(kind)
    if info is None or not info.supported:
        supported = ", ".join(n for n in NAMES if TYPES[n].supported)
        raise ValueError(f"type {kind} is not supported ({supported})")
    if info.family == "Real":
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ValueError(f"expected a {kind} (number), got {brief(value)}{number_hint(value)}")
        try:
            number = float(value)
        except OverflowError:  # an integer beyond any double
            number = math.inf
        if not math.isfinite(number):
            raise ValueError(f"expected a finite {kind}, got {brief(value)}")
        if info.bits == 32 and abs(number) > FLOAT32_MAX:
            raise ValueError(f"expected a {kind} within +/-{FLOAT32_MAX:.8g} (32 bits: a "
                             "larger value would reach the FMU as an infinity), got "
                             f"{brief(value)}")  # fmt: skip
        return number
    if info.bounds is not None:
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        article = "an" if kind[0] in "AEIO" else "a"
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"expected {article} {kind}, got {brief(value)}{number_hint(value)}")
        low, high = info.bounds
        if not low <= value <= high:
            bits = " (32 bits)" if kind in ("Integer", "Enumeration") else ""
            raise ValueError(
                f"expected {article} {kind} in [{low}, {high}]{bits}, got {brief(value)}"
            )
        return value
    if kind == "String":
        if not isinstance(value, str):
            raise ValueError(f"expected a String (text), got {brief(value)}")
        return value
    if isinstance(value, bool) or value in (0, 1):
        return bool(value)
    raise ValueError(f"expected a Boolean (true/false), got {brief(value)}")


def bound(text, kind: str):
    """A ``min``/``max`` attribute of a model description as a number of type ``kind``
    (None when absent or unreadable: no bound)."""
    if text is None or kind not in TYPES or TYPES[kind].family not in ("Real", "Integer",
                                                                       "Enumeration"):  # fmt: skip
        return None
    try:
        value = float(text) if TYPES[kind].family == "Real" else int(text)
    except (TypeError, ValueError):
        return None
    return value if not isinstance(value, float) or math.isfinite(value) else None


def value_of(value, variable):
    """``value`` converted for ``variable`` (an :class:`orchestrator.structure.Variable`):
    its type (:func:`convert`) and its model description's ``min`` and ``max`` (a
    ValueError saying the range otherwise)."""
    value = convert(value, variable.type, dict(variable.items))
    low, high = variable.low, variable.high
    if (low is not None and value < low) or (high is not None and value > high):
        lo = "-inf" if low is None else f"{low:g}"
        hi = "inf" if high is None else f"{high:g}"
        raise ValueError(f"expected a value in [{lo}, {hi}] (min and max in the model "
                         f"description), got {brief(value)}")  # fmt: skip
    return value


def start_value(variable, kind: str):
    """The start value of an fmpy model variable as a Python value of type ``kind``."""
    start = variable.start
    if start is None or kind not in TYPES:
        return start
    if kind == "Boolean":
        return str(start).lower() in ("true", "1")
    if not TYPES[kind].supported:
        return start
    return TYPES[kind].python(start)


def to_c(value, kind: str):
    """A Python value as what a ctypes array of ``kind`` stores (bytes for a String)."""
    return value.encode("utf-8") if kind == "String" else value


def from_c(value, kind: str):
    """What a ctypes array of ``kind`` holds as a Python value (str for a String)."""
    if kind == "String":
        return (value or b"").decode("utf-8", "replace")
    return TYPES[kind].python(value)


def dtype(variables) -> list[tuple[str, type]]:
    """The structured dtype of a result: ``time`` and one column per Variable."""
    return [("time", np.float64)] + [(v.full, TYPES[v.type].dtype) for v in variables]
