"""Detection error against altitude: the rendered camera's vertices against the exact ones.

For each camera height (3 to 45 m) ``--views`` random views (estimators.imaging.scene.random_view:
tilt up to 20 deg, any heading, the whole target in view), rendered with the Camera's default
scene (noise 2 grey levels, the dark target, seed 0) with and without three decoys around the
target, detected as the Camera does (fmus.parts.image_sensor.ImageSensor: expected side from the
height, ``R_vc`` from the pose, minimum confidence 0.3). Writes
``benchmarks/detection_vs_altitude.png`` and prints the table::

    python benchmarks/bench_detection_altitude.py [--views 60]
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from estimators.imaging.scene import place_decoys, random_view  # noqa: E402
from estimators.parameters import CameraIntrinsics  # noqa: E402
from fmus.parts.image_sensor import ImageSensor, RenderParameters, scene_of  # noqa: E402

HEIGHTS = (3, 4, 5, 6, 8, 10, 12, 15, 20, 25, 30, 35, 40, 45)


def vertex_errors(u, n, u_exact, n_exact):
    """``(errors [px] (4,), shift)``: detected against exact vertices, matched up to the
    cyclic shift of least squared error (the detector keeps a cyclic order; its first vertex
    need not be the paper's vertex 1, and the estimator's equations are symmetric in them)."""
    u, n = np.asarray(u, dtype=float), np.asarray(n, dtype=float)
    u_exact, n_exact = np.asarray(u_exact, dtype=float), np.asarray(n_exact, dtype=float)
    shifts = [np.hypot(u - np.roll(u_exact, -s), n - np.roll(n_exact, -s)) for s in range(4)]
    best = min(range(4), key=lambda s: float(np.sum(shifts[s] ** 2)))
    return shifts[best], best


def measure(height: float, views: int, decoys: bool, rng) -> dict:
    """Detection rate, wrong detections and vertex errors [px] at one camera height."""
    params = RenderParameters(render=1)
    cam = CameraIntrinsics()
    errors, detected, wrong = [], 0, 0
    for k in range(views):
        _, R_c, O_c, target, u, n = random_view(rng, heights=(height, height))
        scene = scene_of(params, (target[0], target[1], target[3]), 0.2)
        if decoys:
            extra = place_decoys(k, centre=target[:2], count=3, keep_out=[target[:2]])
            scene = type(scene)(**{**scene.__dict__, "decoys": extra})
        sensor = ImageSensor(params, cam, scene)
        found = sensor.capture(R_c, O_c, target, k)
        if not found.detected:
            continue
        detected += 1
        e, _ = vertex_errors(found.u, found.n, u, n)
        if e.max() > 3.0:
            wrong += 1
        else:
            errors.extend(e)
    e = np.asarray(errors)
    return {
        "height": height,
        "side": cam.fu * 0.4 / height,
        "rate": detected / views,
        "wrong": wrong / views,
        "rms": float(np.sqrt(np.mean(e**2))) if len(e) else math.nan,
        "p95": float(np.percentile(e, 95)) if len(e) else math.nan,
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--views", type=int, default=60, help="views per height")
    parser.add_argument("--out", default=str(ROOT / "benchmarks" / "detection_vs_altitude.png"))
    args = parser.parse_args(argv)
    rows = {}
    for decoys in (False, True):
        rng = np.random.default_rng(11)
        rows[decoys] = [measure(h, args.views, decoys, rng) for h in HEIGHTS]
    print(
        "| height [m] | side [px] | detected | wrong | RMS [px] | 95 % [px] | with 3 decoys: "
        "detected | wrong | RMS [px] |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for a, b in zip(rows[False], rows[True]):
        print(
            f"| {a['height']:.0f} | {a['side']:.1f} | {a['rate']:.0%} | {a['wrong']:.0%} | "
            f"{a['rms']:.3f} | {a['p95']:.3f} | {b['rate']:.0%} | {b['wrong']:.0%} | "
            f"{b['rms']:.3f} |"
        )

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, ax_rate) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for decoys, style in ((False, "o-"), (True, "s--")):
        label = "3 decoys" if decoys else "no decoys"
        h = [r["height"] for r in rows[decoys]]
        ax.plot(h, [r["rms"] for r in rows[decoys]], style, label=f"RMS, {label}")
        ax.plot(h, [r["p95"] for r in rows[decoys]], style, alpha=0.4, label=f"95 %, {label}")
        ax_rate.plot(h, [100 * r["rate"] for r in rows[decoys]], style, label=label)
    ax.set_ylabel("vertex error [px]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    top = ax.secondary_xaxis(
        "top",
        functions=(lambda z: 200.0 / np.maximum(z, 1e-3), lambda s: 200.0 / np.maximum(s, 1e-3)),
    )
    top.set_ticks([40, 20, 10, 8, 6, 5])
    top.set_xlabel("target side in the level image [px]")
    ax_rate.set_ylabel("detected [%]")
    ax_rate.set_xlabel("camera height above the target [m]")
    ax_rate.grid(alpha=0.3)
    ax_rate.legend(fontsize=8)
    fig.suptitle(
        f"Rendered camera: detection against altitude ({args.views} views per height, "
        "noise 2, tilt <= 20 deg)",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(args.out, dpi=90)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
