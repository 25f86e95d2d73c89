"""Regenerate tests/data/paper_reference.csv: the first seconds of configs/paper_ideal.yaml's
run, decimated, for tests/test_paper_reference.py.

The reference is of the idealized config (the paper's world, which was configs/paper.yaml
before the realistic sensing became the main job): the committed rows, made from that file
before it was renamed, show that the idealized world is still today's to the last bits.

    python tests/data/make_paper_reference.py            # the default: 6 s, every 0.1 s

Run it when the science changes on purpose (a model, a gain, the scenario), in the commit that
changes it, and say why in the commit message: the test is there to catch a change nobody
meant. It also prints the closed loop's sensitivity that the test's tolerance is based on
(the largest deviation, per column, of a run whose initial x is moved by 1e-9 m).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

OUT = Path(__file__).resolve().with_name("paper_reference.csv")
#: what the reference keeps: the plant's state and rotor speeds, the target, the camera's
#: features, the vision estimates, the guidance's errors and phase, the controller's wrenches
COLUMNS = (
    "uav.x", "uav.y", "uav.z", "uav.vx", "uav.vy", "uav.vz", "uav.phi", "uav.theta", "uav.psi",
    "uav.w1_actual", "uav.w2_actual", "uav.w3_actual", "uav.w4_actual",
    "target.xt", "target.yt", "target.psit",
    "camera.x_cca", "camera.y_cca", "camera.r_cca", "camera.visible",
    "vision.ex", "vision.ey", "vision.ez", "vision.valid",
    "guidance.ex", "guidance.ey", "guidance.ez", "guidance.phase", "guidance.psi_d",
    "controller.U1", "controller.U2", "controller.U3", "controller.U4",
    "controller.phi_ref", "controller.theta_ref",
)  # fmt: skip
#: the config of the reference
CONFIG = ROOT / "configs" / "paper_ideal.yaml"
#: one row in every EVERY recorded rows (paper_ideal.yaml records every 0.01 s)
EVERY = 10


def reference_run(stop: float, overrides=None) -> np.ndarray:
    from quadtrack import run

    result = run(CONFIG, stop=stop, set=overrides or {})
    return result[::EVERY]


def write(result: np.ndarray, path: Path) -> None:
    names = ("time", *COLUMNS)
    with open(path, "w") as handle:
        handle.write(",".join(names) + "\n")
        for row in result:
            handle.write(",".join(f"{float(row[name]):.17g}" for name in names) + "\n")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stop", type=float, default=6.0, help="simulated seconds")
    args = parser.parse_args(argv)
    result = reference_run(args.stop)
    write(result, OUT)
    moved = reference_run(args.stop, {"uav.x0": 1e-9})
    retuned = reference_run(args.stop, {"controller.lambda_z": 2.0 * 1.001})
    print(f"{OUT}: {len(result)} rows, {len(COLUMNS)} columns")
    print("largest deviation, per column: x0 moved by 1e-9 m; lambda_z 0.1 % higher")
    for name in COLUMNS:
        a, b, c = (np.asarray(r[name], dtype=float) for r in (result, moved, retuned))
        print(f"  {name:24s} {np.max(np.abs(b - a)):10.3g} {np.max(np.abs(c - a)):10.3g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
