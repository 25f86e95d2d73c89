"""What one FMI call costs, and whose cost it is: the C loop's call, ctypes', pythonfmu's
wrapper (its C++ into Python and back) and our adapter's Python.

    python benchmarks/bench_crossing.py [--calls 200000] [--repeat 5]

Per FMU, ``doStep`` and a batched ``getReal``/``setReal`` of 1 and of 20 values (the same
references repeated), each called ``--calls`` times, the lowest CPU time of ``--repeat``
runs, in microseconds per call:

* **C loop**: through the FMU's C function pointer, as :mod:`orchestrator.engine.native`
  calls it (one node whose only work is the call measured; the loop's own cost per tick,
  a few nanoseconds, is in it);
* **ctypes**: the same call as the Python loop makes it (``batch.call()``, the raw step);
* **ctypes, GIL held**: the same function through a ``PYFUNCTYPE`` prototype (the GIL is
  not released around the call, so pythonfmu's ``PyGILState_Ensure`` finds it held): what
  releasing the GIL costs a pythonfmu call;
* **Python alone**: the pythonfmu slave object's own ``do_step``/``get_real``/``set_real``
  called from Python (found with ``gc``): the part of a call that is the FMU's Python.

The FMUs: ``CGain`` (a C FMU: the floor of a call), ``QttGain`` (a trivial pythonfmu FMU: no
model, pythonfmu's own variable getters) and the project's ``GroundTarget`` (pythonfmu with
our adapter, ``fmus/fmi``). pythonfmu's wrapper per call is then "C loop" minus "Python
alone" minus the C FMU's "C loop".
"""

from __future__ import annotations

import argparse
import ctypes
import gc
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from orchestrator.engine import native  # noqa: E402
from orchestrator.engine.node import Node  # noqa: E402
from orchestrator.fmi.slave import open_slave  # noqa: E402


def _slave(name: str, path: Path):
    slave = open_slave(name, path)
    slave.instantiate()
    slave.setup(0.0, None)
    slave.enter_initialization()
    slave.exit_initialization()
    return slave


def _python_instance(class_name: str):
    """The pythonfmu slave object of class ``class_name`` made in this process."""
    for obj in gc.get_objects():
        if type(obj).__name__ == class_name and hasattr(obj, "do_step"):
            return obj
    return None


def _cpu(call, calls: int, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        started = time.process_time()
        call()
        best = min(best, time.process_time() - started)
    return best / calls * 1e6


def _loop(slave, batches, setter: bool, steps: bool, calls: int):
    """A C loop of one node whose work is its batches (sets or gets), with or without its
    step."""
    node = Node(slave.name, slave, 1, 0.001, slave.stepper())
    for batch in batches:
        if setter:
            node.add_set(batch)
        else:
            node.add_get(batch, [str(r) for r in batch.refs], hot=True, checked=False)
    spec = native._node(node)
    if not steps:  # no step: a Python "step" that does nothing
        spec = spec[:3] + (lambda t, h: 0, 0, None, None) + spec[7:14] + (None, None)
    loop = native._tickloop.Loop([spec], False, 0.0, 0.001, calls + 1, calls + 1, None, None)
    return lambda: loop.run(0, calls)


def measure(label: str, slave, real_refs: list[int], class_name: str | None, calls: int,
            repeat: int) -> dict:  # fmt: skip
    rows = {}
    step = slave.stepper()
    _fn = slave._fmu._functions[slave.fmi.do_step]
    comp = slave._fmu.component
    rows["doStep: C loop"] = _cpu(_loop(slave, [], False, True, calls), calls, repeat)
    rows["doStep: ctypes"] = _cpu(lambda: [step(0.0, 0.001) for _ in range(calls)], calls, repeat)
    if slave.fmi.major == "2":
        held = ctypes.PYFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_double,
                                 ctypes.c_double, ctypes.c_int)(native_address(_fn))  # fmt: skip
        rows["doStep: ctypes, GIL held"] = _cpu(
            lambda: [held(comp, 0.0, 0.001, 1) for _ in range(calls)], calls, repeat
        )
    noop = _cpu(_loop(slave, [], False, False, calls), calls, repeat)
    instance = _python_instance(class_name) if class_name else None
    if instance is not None:
        rows["doStep: Python alone"] = _cpu(
            lambda: [instance.do_step(0.0, 0.001) for _ in range(calls)], calls, repeat
        )
    for n in (1, 20):
        refs = (real_refs * 20)[:n]
        get = slave.batch("Real", refs, setter=False)
        put = slave.batch("Real", refs, setter=True)
        for i in range(n):
            put.values[i] = 0.5
        rows[f"getReal x{n}: C loop"] = _cpu(_loop(slave, [get], False, False, calls), calls,
                                             repeat) - noop  # fmt: skip
        rows[f"getReal x{n}: ctypes"] = _cpu(lambda get=get: [get.call() for _ in range(calls)],
                                             calls, repeat)  # fmt: skip
        if instance is not None:
            rows[f"getReal x{n}: Python alone"] = _cpu(
                lambda refs=refs: [instance.get_real(list(refs)) for _ in range(calls)],
                calls, repeat,
            )  # fmt: skip
        if put_refs := [r for r in refs if r in settable(slave)]:
            put = slave.batch("Real", put_refs, setter=True)
            rows[f"setReal x{len(put_refs)}: C loop"] = _cpu(
                _loop(slave, [put], True, False, calls), calls, repeat) - noop  # fmt: skip
            rows[f"setReal x{len(put_refs)}: ctypes"] = _cpu(
                lambda put=put: [put.call() for _ in range(calls)], calls, repeat)  # fmt: skip
            if instance is not None:
                values = [0.5] * len(put_refs)
                rows[f"setReal x{len(put_refs)}: Python alone"] = _cpu(
                    lambda put_refs=put_refs, values=values: [
                        instance.set_real(list(put_refs), values) for _ in range(calls)],
                    calls, repeat)  # fmt: skip
    return {f"{label}: {k}": v for k, v in rows.items()}


def native_address(function) -> int:
    return ctypes.cast(function, ctypes.c_void_p).value


def settable(slave) -> set[int]:
    return {v.valueReference for v in slave.variables.values()
            if v.type == "Real" and v.causality == "input"}  # fmt: skip


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=200_000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args(argv)
    from fmus.fmi.build import fmu_path
    from tests.helpers.master_fmus import build_test_fmus

    fmus = build_test_fmus()
    cases = [("CGain (C)", fmus["CGain"], None), ("QttGain (pythonfmu)", fmus["QttGain"],
             "QttGain"), ("GroundTarget (pythonfmu + fmus/fmi)", fmu_path("GroundTarget"),
             "GroundTarget")]  # fmt: skip
    rows = {}
    for label, path, class_name in cases:
        slave = _slave(label.split()[0].lower(), path)
        reals = [v.valueReference for v in slave.variables.values()
                 if v.type == "Real" and v.causality in ("output", "input")]  # fmt: skip
        rows.update(measure(label, slave, reals, class_name, args.calls, args.repeat))
    width = max(map(len, rows))
    for name, us in rows.items():
        print(f"{name:{width}s} {us:8.3f} us")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
