"""What importing the kinematics into a compiled kernel would cost.

    python benchmarks/bench_kernel_import.py [--steps 20000] [--repeat 3]

``fmus/kernels/plant.py`` keeps its own copies of ``thrust_direction`` and ``euler_rates``
(``tests/test_kernels.py`` proves them equal to :mod:`estimators.geometry` to the last bit).
This compiles, with the build's mypyc options (``-O2 -ffp-contract=off``), two variants into
a temporary folder: the kernel as it is, and the kernel with the two functions imported from
``estimators.geometry`` instead; then it times ``advance`` (one 1 ms communication step, one
RK4 sub-step: four calls of each function) on the same state and checks that both give the
same bits. It prints microseconds per step for each variant, best of ``--repeat``.

A compiled module calls a function of another, uncompiled module through Python (boxed
floats, a tuple built and unpacked): measured on this 2-core machine (shared), 1.91 us per
step with the copies against 10.23 us imported (5.4x), so the copies stay.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
KERNEL = ROOT / "fmus" / "kernels" / "plant.py"
IMPORT = (
    "from estimators.geometry import euler_rates, thrust_direction  "
    "# type: ignore[import-untyped]\n\n\n"
)
SETUP = """
from mypyc.build import mypycify
from setuptools import setup
extensions = mypycify(["plant_copies.py", "plant_imported.py"], opt_level="2", separate=True)
for extension in extensions:
    extension.extra_compile_args += ["-O2", "-ffp-contract=off"]
setup(name="bench_kernel_import", ext_modules=extensions, script_args=["build_ext", "--inplace"])
"""
STATE = (0.1, 0.2, 5.0, 0.3, -0.2, 0.1, 0.05, -0.03, 0.4, 0.1, -0.2, 0.05)
CONSTANTS = (0.7475, 0.008625, 0.008625, 0.01495, 6e-5, 5.567e-4, 5.567e-4, 6.354e-4,
             5.567e-4, 5.567e-4, 6.354e-4, 9.81)  # fmt: skip
AIRFRAME = (3.13e-5, 0.23, 7.5e-7, 0.0, 320.0)
COMMANDS = (240.0, 241.0, 239.0, 240.5)


def variants(folder: Path) -> None:
    """Write and compile the two variants of the plant kernel in ``folder``."""
    source = KERNEL.read_text()
    start, end = source.index("def thrust_direction("), source.index("def wrenches(")
    (folder / "plant_copies.py").write_text(source)
    (folder / "plant_imported.py").write_text(source[:start] + IMPORT + source[end:])
    (folder / "setup_kernels.py").write_text(SETUP)
    done = subprocess.run([sys.executable, "setup_kernels.py"], cwd=folder, capture_output=True,
                          text=True, env=dict(os.environ, PYTHONPATH=str(ROOT)))  # fmt: skip
    if done.returncode != 0:
        sys.exit(f"error: mypyc failed: {(done.stderr or done.stdout)[-2000:]}")


def per_step(kernel, steps: int) -> tuple[float, tuple]:
    """Microseconds per ``advance`` call, and the final state."""
    state, motor = STATE, COMMANDS
    started = time.perf_counter()
    for _ in range(steps):
        state, motor, _landed, _u1, _status = kernel.advance(
            state, motor, COMMANDS, 0.001, 1, 0.0, AIRFRAME, CONSTANTS, (0.0,) * 6, False
        )
    return (time.perf_counter() - started) / steps * 1e6, state


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench_kernel_import_") as tmp:
        variants(Path(tmp))
        sys.path[:0] = [tmp, str(ROOT)]
        import plant_copies
        import plant_imported

        assert plant_copies.COMPILED and plant_imported.COMPILED
        best = {"copies": float("inf"), "imported": float("inf")}
        for _ in range(args.repeat):
            copies, end_copies = per_step(plant_copies, args.steps)
            imported, end_imported = per_step(plant_imported, args.steps)
            assert end_copies == end_imported, "the variants differ"
            best["copies"] = min(best["copies"], copies)
            best["imported"] = min(best["imported"], imported)
    print(f"compiled plant kernel, advance per 1 ms step ({args.steps} steps, best of "
          f"{args.repeat}): own copies {best['copies']:.2f} us, imported from "
          f"estimators.geometry {best['imported']:.2f} us "
          f"({best['imported'] / best['copies']:.1f}x); same bits")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
