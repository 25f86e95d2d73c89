"""Master cost per FMU and step, against a minimal hand-written loop on the same FMUs.

    python benchmarks/bench_master.py [--steps 20000] [--fmus 1 5 10]

A chain of N trivial pythonfmu FMUs (tests/fmu_sources/qtt_gain.py: y = k u), each input
connected to the previous output, stepped at 1 ms with Gauss-Seidel and every output recorded
at every step (the master's ``run``, initialization excluded). The references:

* ``fmpy loop``: preallocated value references, one ``setReal``, ``doStep``, ``getReal`` per
  FMU and step through fmpy's ``FMU2Slave`` methods, values kept in a preallocated numpy array;
* ``ctypes loop``: the same with preallocated ctypes arrays on the raw FMI functions (the
  floor a Python master can reach).

Prints microseconds per FMU and step (best of ``--repeat``) and the ratio master / fmpy loop.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from orchestrator import load, simulate  # noqa: E402
from orchestrator.fmi.slave import Slave  # noqa: E402
from tests.helpers.master_fmus import build_test_fmus  # noqa: E402


def config(fmu: Path, n: int, steps: int) -> dict:
    names = [f"g{i}" for i in range(n)]
    return {
        "experiment": {"stop": steps * 1e-3, "step": 1e-3},
        "components": {name: {"fmu": str(fmu), "parameters": {"k": 1.0}} for name in names},
        "connections": [f"{a}.y -> {b}.u" for a, b in zip(names, names[1:])],
        "record": {"variables": ["*.y"]},
    }


def bench_master(fmu: Path, n: int, steps: int) -> float:
    """Wall time of the master's loop (setup and initialization excluded)."""
    _result, info = simulate(load(config(fmu, n, steps)))
    return info["wall_time"] - info["setup_wall_time"]


def _slaves(fmu: Path, n: int) -> list[Slave]:
    slaves = [Slave(f"m{i}", fmu) for i in range(n)]
    for slave in slaves:
        slave.instantiate()
        slave.setup(0.0)
        slave.enter_initialization()
        slave.exit_initialization()
    return slaves


def _free(slaves) -> None:
    for slave in slaves:
        slave.terminate()
        slave.free()


def bench_fmpy_loop(fmu: Path, n: int, steps: int) -> float:
    slaves = _slaves(fmu, n)
    fmus = [s._fmu for s in slaves]
    u, y = [slaves[0].vr("u")], [slaves[0].vr("y")]
    out = np.zeros((steps + 1, n))
    started = time.perf_counter()
    for k in range(steps):
        t = k * 1e-3
        previous = 0.0
        row = out[k + 1]
        for i, f in enumerate(fmus):
            f.setReal(u, [previous])
            f.doStep(t, 1e-3)
            previous = f.getReal(y)[0]
            row[i] = previous
    elapsed = time.perf_counter() - started
    _free(slaves)
    return elapsed


def bench_ctypes_loop(fmu: Path, n: int, steps: int) -> float:
    slaves = _slaves(fmu, n)
    sets = [s.batch("Real", [s.vr("u")], setter=True) for s in slaves]
    gets = [s.batch("Real", [s.vr("y")], setter=False) for s in slaves]
    steppers = [s.stepper() for s in slaves]
    parts = list(zip(sets, steppers, gets))
    out = np.zeros((steps + 1, n))
    started = time.perf_counter()
    for k in range(steps):
        t = k * 1e-3
        previous = 0.0
        row = out[k + 1]
        for i, (s, do_step, g) in enumerate(parts):
            s.values[0] = previous
            if s.call() > 1 or do_step(t, 1e-3) > 1 or g.call() > 1:
                raise RuntimeError("FMU call failed")
            previous = g.values[0]
            row[i] = previous
    elapsed = time.perf_counter() - started
    _free(slaves)
    return elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--fmus", type=int, nargs="+", default=[1, 5, 10])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    fmu = build_test_fmus()["QttGain"]
    print(f"{args.steps} steps of 1 ms, chain of trivial pythonfmu FMUs, recording every step")
    print(
        f"{'FMUs':>4s} {'master':>10s} {'fmpy loop':>10s} {'ctypes loop':>12s} "
        f"{'master/fmpy':>12s}   [us per FMU and step]"
    )
    for n in args.fmus:
        per = {}
        for label, bench in (
            ("master", bench_master),
            ("fmpy", bench_fmpy_loop),
            ("ctypes", bench_ctypes_loop),
        ):
            best = min(bench(fmu, n, args.steps) for _ in range(args.repeat))
            per[label] = 1e6 * best / (n * args.steps)
        print(
            f"{n:4d} {per['master']:10.2f} {per['fmpy']:10.2f} {per['ctypes']:12.2f} "
            f"{per['master'] / per['fmpy']:12.2f}"
        )


if __name__ == "__main__":
    main()
