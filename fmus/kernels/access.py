"""The FMI adapters' batched get and set of a model's attributes (:mod:`fmus.fmi.binding`):
the per-value work of every ``fmi2GetReal``/``fmi2SetReal`` (``fmi3GetFloat64`` ...) a host
makes, compiled with mypyc like the other kernels (``fmus.kernels``), Python otherwise.

pythonfmu calls ``get_real(vrs)`` and ``set_real(vrs, values)`` by name on the slave object;
the adapter binds these functions to its model (``functools.partial``), so that a call
runs no Python frame when compiled: per value one dictionary lookup of the value
reference's name, one of the attribute and the type's conversion (``float``, ``int``,
``bool``: what the adapter always did). A value reference that is not a variable of the type
is a ``TypeError`` naming it (a get) or the adapter's refusal (a set: ``refuse(vr)`` logs
and raises), as before.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any


def _probe() -> None:
    """A function whose type tells whether this module runs compiled."""


#: True when this module is the mypyc-compiled extension, False when it runs as Python
COMPILED: bool = not hasattr(_probe, "__code__")


def _not_of(kind: str, names: dict[Any, str], vrs: list[Any]) -> None:
    """Raise the TypeError naming the first of ``vrs`` that is no variable of ``kind``
    (if none is: the KeyError was the model's, re-raised by the caller)."""
    for vr in vrs:
        if vr not in names:
            raise TypeError(f"value reference {vr} is not a {kind} variable") from None


def get_floats(values: dict[str, Any], names: dict[Any, str], vrs: list[Any]) -> list[Any]:
    """``[float(values[names[vr]]) for vr in vrs]``."""
    try:
        return [float(values[names[vr]]) for vr in vrs]
    except KeyError:
        _not_of("float", names, vrs)
        raise


def get_ints(values: dict[str, Any], names: dict[Any, str], vrs: list[Any]) -> list[Any]:
    """``[int(values[names[vr]]) for vr in vrs]``."""
    try:
        return [int(values[names[vr]]) for vr in vrs]
    except KeyError:
        _not_of("int", names, vrs)
        raise


def get_bools(values: dict[str, Any], names: dict[Any, str], vrs: list[Any]) -> list[Any]:
    """``[bool(values[names[vr]]) for vr in vrs]``."""
    try:
        return [bool(values[names[vr]]) for vr in vrs]
    except KeyError:
        _not_of("bool", names, vrs)
        raise


# set_floats, set_ints and set_bools are one loop written three times on purpose: with the
# conversion (float, int, bool) spelled in the loop mypyc compiles each to a direct C call;
# passing the conversion as an argument would make it a Python call per value, the cost this
# module exists to remove (benchmarks/bench_crossing.py).
def set_floats(values: dict[str, Any], names: dict[Any, str], refuse: Callable[[Any], None],
               vrs: list[Any], given: list[Any]) -> None:  # fmt: skip
    """``values[names[vr]] = float(value)`` for each pair, in order; ``refuse(vr)`` for a
    reference not settable (it raises: the values before it are set, as one by one)."""
    for vr, value in zip(vrs, given):
        name = names.get(vr)
        if name is None:
            refuse(vr)
            return
        values[name] = float(value)


def set_ints(values: dict[str, Any], names: dict[Any, str], refuse: Callable[[Any], None],
             vrs: list[Any], given: list[Any]) -> None:  # fmt: skip
    """As :func:`set_floats` with ``int``."""
    for vr, value in zip(vrs, given):
        name = names.get(vr)
        if name is None:
            refuse(vr)
            return
        values[name] = int(value)


def set_bools(values: dict[str, Any], names: dict[Any, str], refuse: Callable[[Any], None],
              vrs: list[Any], given: list[Any]) -> None:  # fmt: skip
    """As :func:`set_floats` with ``bool``."""
    for vr, value in zip(vrs, given):
        name = names.get(vr)
        if name is None:
            refuse(vr)
            return
        values[name] = bool(value)
