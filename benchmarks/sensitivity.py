"""The sensitivity of the mission to each error source of the realistic suite
(configs/parts/realistic.yaml), alone and all together, and the idealized world against it
(results/README.md, "Sensitivity").

    python benchmarks/sensitivity.py                       # every row, seed 7, 2 workers
    python benchmarks/sensitivity.py --rows none imu --seeds 7 1 --workers 1
    python benchmarks/sensitivity.py --store results/sensitivity   # each run kept, reused

Each row is paper.yaml (realistic wiring: the attitude estimator, the altimeter, the
guidance's own footprint; the same controller tuning) with every error source switched off
but the row's (``none``: all off; ``all``: paper.yaml itself), run in process. The sources:

* ``imu``: the MEMS gyroscope's and accelerometer's errors (noise, turn-on bias, bias
  instability, scale factor, misalignment) and the magnetometer's (noise, hard iron);
* ``altimeter``: the barometer's noise and drift, the rangefinder's noise;
* ``gps``: its 5 Hz rate, its drift and white noise (else the truth every step);
* ``latency``: the camera's 50 ms (else 0);
* ``lens``: the true lens's distortion and the calibration's error (else a pinhole known
  exactly);
* ``airframe``: the motor lag and the rotor drag (else ideal motors and the OS4's drag).

The camera's pixel noise (0.5 px) is on in every row, as in the idealized configs. Rows
``ideal`` (configs/paper_ideal.yaml), ``pid`` (configs/paper_pid.yaml, the cascaded PID on
the same realistic suite), ``sign`` (configs/paper_sign.yaml: the sign law on it) run those
configs; ``pid_ideal`` and ``sign_ideal`` the same swaps on the idealized sensors. Columns:
the settled error (RMS / max), the time to lock, the chattering per axis at the controller's
1 ms step (docs/metrics.md).
"""

from __future__ import annotations

import argparse
import json
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MEMS = ("noise_density", "bias", "bias_instability", "random_walk", "scale", "misalignment")

OFF = {
    "imu": {**{f"uav.{s}_{n}": 0.0 for s in ("gyro", "acc") for n in MEMS},
            "uav.mag_noise": 0.0, "uav.mag_hard_iron": 0.0},
    "altimeter": {"uav.baro_noise": 0.0, "uav.baro_drift": 0.0, "uav.range_noise": 0.0},
    "gps": {"uav.gps_rate": 0.0, "uav.gps_drift": 0.0, "uav.gps_drift_z": 0.0,
            "uav.gps_pos_noise": 0.0, "uav.gps_vel_noise": 0.0},
    "latency": {"camera.latency": 0.0},
    "lens": {"camera.k1": 0.0, "camera.k2": 0.0, "camera.p1": 0.0, "camera.p2": 0.0,
             "camera.calibrated": 0, "parameters.camera_f": 0.004,
             "parameters.camera_u0": 320.0, "parameters.camera_n0": 240.0},
    "airframe": {"uav.motor_tau": 0.0, "uav.kftx": 5.567e-4, "uav.kfty": 5.567e-4,
                 "uav.kftz": 6.354e-4, "controller.kftx": 5.567e-4,
                 "controller.kfty": 5.567e-4, "controller.kftz": 6.354e-4},
}  # fmt: skip
SIGN = {f"controller.Phi_{loop}": 0.0 for loop in ("x", "y", "z", "phi", "theta", "psi")}
#: the rows that run a config of their own: (config, overrides)
CONFIGS = {
    "ideal": ("paper_ideal.yaml", {}),
    "pid": ("paper_pid.yaml", {}),
    "sign": ("paper_sign.yaml", {}),
    "pid_ideal": ("paper_scenario.yaml", {"components.controller.fmu": "PidController"}),
    "sign_ideal": ("paper_ideal.yaml", SIGN),
}
ROWS = ("ideal", "none", *OFF, "all", "pid", "pid_ideal", "sign", "sign_ideal")
COLUMNS = ("horizontal_error_rms_settled", "horizontal_error_max_settled", "time_to_lock",
           "chattering_roll", "chattering_pitch", "chattering_yaw")  # fmt: skip


def overrides(row: str) -> tuple[str, dict]:
    """(config, overrides) of a row."""
    if row in CONFIGS:
        return CONFIGS[row]
    values = {}
    for source, off in OFF.items():
        if row not in (source, "all"):
            values.update(off)
    return "paper.yaml", values


def run(row: str, seed: int, store: str | None = None) -> dict:
    """The metrics of one row and seed; with ``store``, kept in ``store/<row>-<seed>.json``
    and read from there when a run before left them (an interrupted table resumes)."""
    from quadtrack import load, simulate

    kept = Path(store) / f"{row}-{seed}.json" if store else None
    if kept is not None and kept.exists():
        return json.loads(kept.read_text())
    config, values = overrides(row)
    values = {**values, "experiment.seed": seed, "mission.figures": False}
    with tempfile.TemporaryDirectory() as out:
        simulate(load(str(ROOT / "configs" / config), values), out=out, in_process=True)
        metrics = json.loads((Path(out) / "metrics.json").read_text())
    if kept is not None:
        kept.write_text(json.dumps(metrics))
    return metrics


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", nargs="+", default=list(ROWS), choices=ROWS)
    parser.add_argument("--seeds", nargs="+", type=int, default=[7])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--store", help="keep each run's metrics in this folder (and reuse them)")
    args = parser.parse_args()
    if args.store:
        Path(args.store).mkdir(parents=True, exist_ok=True)
    jobs = [(row, seed) for row in args.rows for seed in args.seeds]
    with ProcessPoolExecutor(args.workers) as pool:
        runs = pool.map(run, *zip(*jobs), [args.store] * len(jobs))
        metrics = dict(zip(jobs, runs))
    print("| row | seed | " + " | ".join(COLUMNS) + " |")
    print("|---" * (len(COLUMNS) + 2) + "|")
    for (row, seed), m in metrics.items():
        cells = [f"{m.get(c):.4g}" if isinstance(m.get(c), float) else str(m.get(c))
                 for c in COLUMNS]  # fmt: skip
        print(f"| {row} | {seed} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
