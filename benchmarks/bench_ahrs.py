"""The attitude estimator in the loop of the mission: its errors against the true attitude in
each manoeuvre, the mission's metrics, and the per-step cost of the estimator and the MEMS
sensors (docs/sensors.md, "Measured").

    python benchmarks/bench_ahrs.py                     # paper_ideal.yaml
    python benchmarks/bench_ahrs.py --config configs/paper_ideal.yaml --stop 60 --seed 3

Each config (of the idealized sensors: configs/paper.yaml has the estimator already,
through configs/parts/realistic.yaml) runs in process with configs/parts/ahrs.yaml on top
(the estimator's attitude, rates and yaw rate at the controller, the guidance and the vision
estimator). The windows:
the climb to 5 m and the fly-to (guidance phase CROSS, split where z first reaches 4.9 m),
the climb to 20 m and the search circle (SEARCH, split where z first reaches 19.5 m), the
first 20 s of TRACK (the lock) and the rest (settled). Angles in degrees.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import timeit
from pathlib import Path

import numpy as np

from quadtrack import load, simulate

ROOT = Path(__file__).resolve().parents[1]
PART = ROOT / "configs" / "parts" / "ahrs.yaml"


def windows(r):
    """(name, mask) of the mission's manoeuvres in the result ``r``."""
    t, z, phase = r["time"], r["uav.z"], r["guidance.phase"]
    first = lambda mask: t[np.argmax(mask)] if mask.any() else np.inf  # noqa: E731
    cross, search, track = phase == 0, phase == 1, phase >= 2
    t5 = first(cross & (z >= 4.9))
    t20 = first(search & (z >= 19.5))
    t_track = first(track)
    return [
        ("climb to 5 m", cross & (t < t5) & (t >= 0.3)),
        ("fly-to at 5 m", cross & (t >= t5)),
        ("climb to 20 m", search & (t < t20)),
        ("search circle", search & (t >= t20)),
        ("track: lock (20 s)", track & (t < t_track + 20.0)),
        ("track: settled", track & (t >= t_track + 20.0)),
    ]


def horizontal_acceleration(r):
    """|a_h| of the true motion, from the recorded velocity (central differences)."""
    t = r["time"]
    ax = np.gradient(r["uav.vx"], t)
    ay = np.gradient(r["uav.vy"], t)
    return np.hypot(ax, ay)


def measure(config: str, stop: float, seed: int | None):
    overrides = [] if seed is None else [f"experiment.seed={seed}"]
    with tempfile.TemporaryDirectory() as out:
        # a file, not a dict: a dict's extends list merges its files in the other order
        wrapper = Path(out) / "with_ahrs.yaml"
        wrapper.write_text(f"extends: [{Path(config).resolve()}, {PART}]\n")
        system = load(wrapper, overrides, stop=stop)
        r, info = simulate(system, out=Path(out) / "run", in_process=True)
        metrics = json.loads((Path(out) / "run" / "metrics.json").read_text())
    print(f"\n## {config} (+ parts/ahrs.yaml), {info['status']}, seed {system.experiment.seed}")
    print("| window | roll rms / max | pitch rms / max | yaw rms / max | |a_h| rms | GPS used |")
    print("|---|---|---|---|---|---|")
    accel = horizontal_acceleration(r)
    for name, mask in windows(r):
        if not mask.any():
            continue
        cells = []
        for est, true in (("phi", "phi"), ("theta", "theta"), ("psi", "psi")):
            e = np.degrees(r[f"ahrs.{est}"][mask] - r[f"uav.{true}"][mask])
            cells.append(f"{np.sqrt(np.mean(e**2)):.3f} / {np.max(np.abs(e)):.3f}")
        a = np.sqrt(np.mean(accel[mask] ** 2))
        used = np.mean(r["ahrs.gps_used"][mask])
        print(f"| {name} | {' | '.join(cells)} | {a:.2f} m/s2 | {used:.2f} |")
    keys = ("time_to_lock", "horizontal_error_rms_settled", "horizontal_error_max_settled",
            "altitude_error_relative", "in_view_share", "losses")  # fmt: skip
    print("metrics:", {k: round(metrics[k], 4) for k in keys})


def cost():
    setup = (
        "from estimators.attitude.complementary import ComplementaryFilter, AttitudeParameters\n"
        "f = ComplementaryFilter(AttitudeParameters())\n"
        "f.align((0.01, -0.02, 9.8), (2.5e-5, 1e-6, -4.3e-5))\n"
        "import itertools; k = itertools.count(1)\n"
        "g, a, m = (0.001, -0.002, 0.003), (0.01, -0.02, 9.8), (2.5e-5, 1e-6, -4.3e-5)\n"
    )
    for label, gps in (("GPS in use", "(0.001 * (n % 7), 0.0, 0.0), True"),
                       ("GPS out of use", "(0.0, 0.0, 0.0), False")):  # fmt: skip
        stmt = f"n = next(k); f.step(n * 1e-3, 1e-3, g, a, m, {gps})"
        best = min(timeit.repeat(stmt, setup, number=20000, repeat=5)) / 20000
        print(f"estimator step ({label}): {best * 1e6:.1f} us")
    setup = (
        "from fmus.quadrotor import QuadrotorModel\n"
        "p = QuadrotorModel(z0=2.0); p.initialize()\n"
        "s, st, f, out = p._mems, p._state, (0.0, 0.0, 9.81), {}\n"
        "import itertools; k = itertools.count(1)\n"
    )
    stmt = "s.sample(next(k) * 1e-3, st, f, out)"
    best = min(timeit.repeat(stmt, setup, number=20000, repeat=5)) / 20000
    from fmus.kernels import mems

    print(f"MEMS sensors per 1 ms step (kernel compiled: {mems.COMPILED}): {best * 1e6:.1f} us")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", action="append",
                        help="configs to run (default: paper_ideal.yaml)")
    parser.add_argument("--stop", type=float, default=120.0)
    parser.add_argument("--seed", type=int, default=None)
    parser.add_argument("--no-cost", action="store_true")
    args = parser.parse_args()  # fmt: skip
    configs = args.config or [str(ROOT / "configs" / "paper_ideal.yaml")]
    if not args.no_cost:
        cost()
    for config in configs:
        measure(config, args.stop, args.seed)


if __name__ == "__main__":
    main()
