"""The static Allan analysis of the MEMS gyroscope and accelerometer, over several seeds: the
numbers behind tests/test_allan.py and docs/sensors.md, "Checked against".

    python benchmarks/allan_imu.py [--seeds 5]

For each sensor and seed: ADEV(1 s) / N from 200 s at 1 kHz (the noise density, ARW / VRW),
and from a long record at 2 Hz (12000 s for the gyroscope, 4000 s for the accelerometer) the
bias instability read off the Allan curve (the hump with the white noise taken off, / 0.664)
against the datasheet's B, with the tau of the hump's peak in units of the correlation time,
and the range of ADEV over the model's analytic curve (taus with at least 20 clusters).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.test_allan import (  # noqa: E402  (the test's record and Allan helpers)
    ACC_BMI088,
    FLICKER_FLOOR,
    GYRO_BMI088,
    model_avar,
    pooled_adev,
    record,
)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    args = parser.parse_args()
    print("| sensor | seed | ADEV(1 s) / N | B read / B | peak tau / tau_c | ADEV / model |")
    print("|---|---|---|---|---|---|")
    for prefix, datasheet, seconds in (("gyro", GYRO_BMI088, 12000.0),
                                       ("acc", ACC_BMI088, 4000.0)):  # fmt: skip
        N, B, tau_c = datasheet[1], datasheet[3], datasheet[4]
        for seed in range(args.seeds):
            _, short = pooled_adev(record(prefix, 1000.0, 200.0, seed=str(seed)), 1000.0, [1.0])
            taus = np.geomspace(1.0, seconds / 10.0, 25)
            taus, adev = pooled_adev(record(prefix, 2.0, seconds, seed=str(seed)), 2.0, taus)
            ratio = (adev / np.sqrt(model_avar(taus, N, B, tau_c)))[taus <= seconds / 20.0]
            late = taus >= tau_c / 3.0
            hump = np.sqrt(np.clip(adev**2 - N**2 / taus, 0.0, None))[late]
            print(f"| {prefix} | {seed} | {short[0] / N:.3f} | "
                  f"{np.max(hump) / FLICKER_FLOOR / B:.3f} | "
                  f"{taus[late][np.argmax(hump)] / tau_c:.2f} | "
                  f"{ratio.min():.2f} - {ratio.max():.2f} |")  # fmt: skip


if __name__ == "__main__":
    main()
