"""Render + detect cost per 640 x 480 frame (estimators.imaging.scene, estimators.imaging.detector).

    python benchmarks/bench_render.py [--frames 200] [--decoys 8] [--blur 0] [--accuracy 1000]
                                      [--out PATH]

A descent of ``--frames`` frames from 20 m to 4 m above a target that moves at 1 m/s; the
UAV follows it with a lag, rolls and pitches by up to 8 deg (slow sinusoids) and yaws slowly,
so the target wanders in the image. Each frame is rendered (default Scene: texture, noise
2 grey levels) and detected with the previous detection as the region-of-interest hint
(full-frame search on the first frame or after a loss). Reported: the median and 90th
percentile wall time of render, detect and both, the detection rate and the vertex error
RMS against the exact projection. A second pass times detection without the hint (full
frame every time). Then ``--accuracy`` random views (estimators.imaging.scene.random_view: 4 to
25 m, tilt up to 20 deg, whole target in view) per scene variant: detection rate, wrong
object rate (> 3 px RMS from the exact projection) and vertex RMS, overall and by size.
Writes ``benchmarks/RESULTS_render.md`` unless ``--out -``.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from estimators.imaging.detector import detect  # noqa: E402
from estimators.imaging.scene import (  # noqa: E402
    Scene,
    camera_pose,
    place_decoys,
    project_points,
    random_view,
    render,
    target_vertices,
)
from estimators.vision.equations import CameraIntrinsics, virtual_rotation  # noqa: E402

CAM = CameraIntrinsics()


def trajectory(frames: int):
    """Per frame: (R_c, O_c, target pose, phi, theta, camera height)."""
    out = []
    for k in range(frames):
        t = k / 30.0
        xt, yt, psit = 1.0 * t, 0.3 * math.sin(0.5 * t), 0.2 * t
        z = 20.0 - 16.0 * k / max(frames - 1, 1)
        phi = math.radians(8.0) * math.sin(0.9 * t)
        theta = math.radians(8.0) * math.cos(0.7 * t)
        psi = 0.3 + 0.1 * t
        x, y = xt - 0.4 - 0.5 * math.sin(0.6 * t), yt + 0.3 * math.cos(0.4 * t)
        R_c, O_c = camera_pose(x, y, z, phi, theta, psi)
        out.append((R_c, O_c, (xt, yt, 0.0, psit), phi, theta, O_c[2]))
    return out


def run(scene: Scene, traj, use_previous: bool):
    t_render, t_detect, cpu, errors, detected = [], [], [], [], 0
    previous = None
    for k, (R_c, O_c, target, phi, theta, height) in enumerate(traj):
        c0 = time.process_time()
        t0 = time.perf_counter()
        img = render(scene, R_c, O_c, target, CAM, frame_index=k)
        t1 = time.perf_counter()
        det = detect(
            img,
            CAM.fu * 2 * scene.half_size / height,
            contrast=scene.contrast,
            R_vc=virtual_rotation(phi, theta),
            previous=previous,
            edge_band=2.0 + 2.5 * scene.blur,
        )
        t2 = time.perf_counter()
        cpu.append(time.process_time() - c0)
        t_render.append(t1 - t0)
        t_detect.append(t2 - t1)
        if use_previous:
            previous = det if det.detected else None
        if det.detected:
            detected += 1
            u, n, _ = project_points(R_c, O_c, target_vertices(target, scene.half_size), CAM)
            du, dn = np.array(det.u), np.array(det.n)
            errors.append(
                min(
                    np.mean((np.roll(du, s) - u) ** 2 + (np.roll(dn, s) - n) ** 2) for s in range(4)
                )
            )
    t_render, t_detect = np.array(t_render) * 1e3, np.array(t_detect) * 1e3
    return {
        "render": t_render,
        "detect": t_detect,
        "total": t_render + t_detect,
        "cpu": np.array(cpu) * 1e3,
        "rate": detected / len(traj),
        "rms": math.sqrt(np.mean(errors)) if errors else math.nan,
    }


def accuracy(label: str, scene_of, frames: int, seed: int, band: float = 2.0):
    """One markdown row: detection %, wrong %, RMS overall and for sides < 12 / >= 12 px."""
    rng = np.random.default_rng(seed)
    errors, sides, misses, wrong = [], [], 0, 0
    for k in range(frames):
        (phi, theta, _), R_c, O_c, target, u, n = random_view(rng, cam=CAM)
        scene = scene_of(rng, target)
        side = CAM.fu * 2 * scene.half_size / O_c[2]
        img = render(scene, R_c, O_c, target, CAM, frame_index=k)
        det = detect(
            img, side, contrast=scene.contrast, R_vc=virtual_rotation(phi, theta), edge_band=band
        )
        if not det.detected:
            misses += 1
            continue
        du, dn = np.array(det.u), np.array(det.n)
        err = min(
            math.sqrt(np.mean((np.roll(du, -s) - u) ** 2 + (np.roll(dn, -s) - n) ** 2))
            for s in range(4)
        )
        if err > 3.0:
            wrong += 1
        else:
            errors.append(err)
            sides.append(side)
    e, sd = np.array(errors), np.array(sides)

    def rms(x):
        return f"{math.sqrt(np.mean(x**2)):.3f}" if len(x) else "-"

    return (
        f"| {label} | {frames} | {100 * (frames - misses) / frames:.1f} % | "
        f"{100 * wrong / frames:.2f} % | {rms(e)} | {rms(e[sd < 12])} | {rms(e[sd >= 12])} | "
        f"{e.max() if len(e) else math.nan:.2f} |"
    )


def with_decoys(noise: float):
    def scene_of(rng, target):
        decoys = place_decoys(
            int(rng.integers(1 << 30)),
            target[:2],
            6,
            (1.0, 2.5),
            keep_out=[target[:2]],
            clearance=1.2,
        )
        return Scene(noise=noise, decoys=decoys)

    return scene_of


def pass_cost() -> tuple[float, float]:
    """Median ms of one whole-image float32 add (into a preallocated array) and of one uint8
    comparison, 640 x 480: the unit the pass counts are in."""
    a = np.random.default_rng(0).random((480, 640), dtype=np.float32)
    out = np.empty_like(a)
    b = (a * 255).astype(np.uint8)
    f32, u8 = [], []
    for _ in range(200):
        t0 = time.perf_counter()
        np.add(a, a, out=out)
        t1 = time.perf_counter()
        np.less(b, 100)
        t2 = time.perf_counter()
        f32.append(t1 - t0)
        u8.append(t2 - t1)
    return 1e3 * float(np.median(f32)), 1e3 * float(np.median(u8))


PASSES = (
    "Whole-image (640 x 480) passes. Render: 15 = ground 11 (3 linear functions of (u, n) in "
    "float32, 2 divisions, 2 casts to int32, 2 bit masks, 1 or into the int64 index, 1 "
    "gather from the texture tile) + noise 4 (widen to int16, add the noise window, clip, "
    "narrow to uint8); +2 when the horizon is in view, +4 (2 ceil(3 blur) + 1) + 8 with blur; "
    "the target and the decoys touch only their bounding boxes. Detection with a previous "
    "detection: none (the region of interest only). Full-frame search: about 6, on uint8, "
    "int8 and bool arrays (threshold image by block repetition, comparison, padded copy, "
    "transitions, flatnonzero), each several times cheaper than a float32 pass."
)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=200)
    parser.add_argument("--decoys", type=int, default=8, help="also time a scene with decoys")
    parser.add_argument("--blur", type=float, default=0.0)
    parser.add_argument("--accuracy", type=int, default=1000, help="frames per variant, 0: none")
    parser.add_argument("--out", default=str(ROOT / "benchmarks" / "RESULTS_render.md"))
    args = parser.parse_args(argv)
    traj = trajectory(args.frames)
    path = [(1.0 * k / 30.0, 0.3 * math.sin(0.5 * k / 30.0)) for k in range(0, args.frames, 5)]
    decoys = place_decoys(
        7, (path[len(path) // 2][0], 0.0), args.decoys, (1.0, 4.0), keep_out=path, clearance=1.3
    )
    scenes = [("no decoys", Scene(blur=args.blur))]
    if args.decoys:
        scenes.append((f"{args.decoys} decoys", Scene(decoys=decoys, blur=args.blur)))
    rows = []
    modes = (("ROI from the previous detection", True), ("full frame every time", False))
    for name, scene in scenes:
        run(scene, traj[:5], True)  # warm-up: texture and noise tiles, first calls
        for label, hint in modes:
            rows.append((f"{name}, {label}", run(scene, traj, hint)))
    lines = [
        "# Render + detect benchmark (estimators.imaging.scene, estimators.imaging.detector)",
        "",
        f"Command: `python benchmarks/bench_render.py --frames {args.frames} --decoys "
        f"{args.decoys} --blur {args.blur}`",
        f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}, numpy {np.__version__}. **The machine was shared "
        "with other agents** while this ran: the times are indicative (medians are robust to "
        "the occasional preemption, the 90th percentiles less so).",
        "",
        f"Descent of {args.frames} frames from 20 m to 4 m (target side 10 to 50 px), "
        f"noise {scenes[0][1].noise} grey levels, blur {args.blur} px; the decoys (if any) "
        "are placed along the target's path, at least 1.3 m from it.",
        "",
        PASSES,
        "",
        "Reference costs, measured now: one float32 pass {:.3f} ms, one uint8 comparison "
        "{:.3f} ms (medians of 200).".format(*pass_cost()),
        "",
        "| scene, detection | render median [ms] | detect median [ms] | total median [ms] "
        "| total p90 [ms] | CPU time median [ms] | detected | vertex RMS [px] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for label, r in rows:
        lines.append(
            f"| {label} | {np.median(r['render']):.2f} | {np.median(r['detect']):.2f} | "
            f"{np.median(r['total']):.2f} | {np.percentile(r['total'], 90):.2f} | "
            f"{np.median(r['cpu']):.2f} | "
            f"{100 * r['rate']:.1f} % | {r['rms']:.3f} |"
        )
    if args.accuracy:
        lines += [
            "",
            f"Accuracy over random views (`--accuracy {args.accuracy}`): camera 4 to 25 m, tilt "
            "up to 20 deg, whole target in view (side 8 to 50 px); detection with `R_vc`, no "
            "`previous`; wrong = more than 3 px RMS from the exact projection.",
            "",
            "| scene | frames | detected | wrong object | vertex RMS [px] | RMS side < 12 px "
            "| RMS side >= 12 px | max [px] |",
            "|---|---|---|---|---|---|---|---|",
            accuracy("no noise", lambda rng, t: Scene(noise=0.0), args.accuracy, 1),
            accuracy("default (noise 2)", lambda rng, t: Scene(), args.accuracy, 2),
            accuracy("6 decoys, no noise", with_decoys(0.0), args.accuracy, 3),
            accuracy("6 decoys, noise 2", with_decoys(2.0), args.accuracy, 4),
            accuracy(
                "bright (+60), blur 0.8 px, band 4 px",
                lambda rng, t: Scene(contrast=60.0, blur=0.8),
                args.accuracy,
                5,
                band=4.0,
            ),
        ]
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out != "-":
        Path(args.out).write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
