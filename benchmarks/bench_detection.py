"""Detection under the detector's acceptance cases (seeded random frames): detection,
wrong-object and false-positive rates, vertex error, and the cost per frame (render and
detect apart).

    python benchmarks/bench_detection.py [--frames 200] [--renderer both] [--out PATH]

Frames: ``estimators.imaging.scene.random_view`` (camera 4 to 25 m unless stated, tilt up to
20 deg, any heading, the whole target in view), the detector told only what a UAV knows: the
altimeter's height (the true one times the case's prior factor), the attitude (``R_vc``),
the polarity and, for the coded case, the target's code. Wrong object: a detection more than
3 px RMS from the exact projection. Two renderers: the project's (``scene.render``) and an
independent one, OpenCV (``cv2.fillPoly`` at 8x supersampling, area-averaged with
``cv2.resize(INTER_AREA)``; the vertices from ``cv2.projectPoints``; its own ground texture,
Gaussian-filtered noise of OpenCV's generator, and its own blur, motion blur, shadow and
impulses), so that the detector is not only measured on its own images. Costs: median CPU
time (``time.process_time``) of the project's render and of the detection, full frame and
with the region of interest of the previous frame's detection (the target moved by 1 px).
Writes ``benchmarks/RESULTS_detection.md`` unless ``--out -``.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import re
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from estimators.imaging.decoys import Decoy, place_clutter  # noqa: E402
from estimators.imaging.detector import detect, level_rotation  # noqa: E402
from estimators.imaging.scene import Scene, random_view, render, target_vertices  # noqa: E402
from estimators.parameters import CameraIntrinsics  # noqa: E402

CAM = CameraIntrinsics()
K = np.array([[CAM.fu, 0.0, CAM.u0], [0.0, CAM.fn, CAM.n0], [0.0, 0.0, 1.0]])

#: name -> (scene keywords, options): heights, tilt range [deg], prior factor, motion [px],
#: twins (identical-outline decoys, coded), clutter (target absent).
CASES = {
    "base, noise 2": ({}, {}),
    "ground texture std 25": ({"texture_std": 25.0}, {}),
    "tilt 30-40 deg": ({}, {"tilt": (30.0, 40.0)}),
    "motion blur 5 px": ({}, {"motion": 5.0}),
    "motion blur 9 px": ({}, {"motion": 9.0}),
    "optical blur 1.5 px": ({"blur": 1.5}, {}),
    "contrast -25": ({"contrast": -25.0}, {}),
    "30-45 m": ({}, {"heights": (30.0, 45.0)}),
    "45-60 m": ({}, {"heights": (45.0, 60.0)}),
    "hard shadow across the target": ({"shadow_depth": 0.5}, {"shadow": True}),
    "salt and pepper 1 %": ({"salt_pepper": 0.01}, {}),
    "salt and pepper 5 %": ({"salt_pepper": 0.05}, {}),
    "altitude prior 10 % off": ({}, {"prior": 1.1}),
    "altitude prior 20 % off": ({}, {"prior": 0.8}),
    "coded target, identical twin 0.8-3 m": ({"code_id": 1}, {"twin": True}),
    "empty ground, 15 target-like blobs": ({}, {"clutter": True}),
}


def frame(rng, case: str, k: int):
    """(scene, R_c, O_c, target, exact u, n, prior side, motion, code_id, target present)."""
    kw, opt = CASES[case]
    lo, hi = opt.get("tilt", (0.0, 20.0))
    while True:
        (phi, theta, _), R_c, O_c, target, uu, nn = random_view(
            rng, heights=opt.get("heights", (4.0, 25.0)), max_tilt=math.radians(hi), cam=CAM
        )
        if math.degrees(math.hypot(phi, theta)) >= lo:
            break
    a = rng.uniform(0.0, 2.0 * math.pi)
    motion = opt.get("motion", 0.0) * np.array([math.cos(a), math.sin(a)])
    decoys = ()
    if opt.get("twin"):
        b, r = rng.uniform(0.0, 2.0 * math.pi), rng.uniform(0.8, 3.0)
        decoys = (Decoy("rect", target[0] + r * math.cos(b), target[1] + r * math.sin(b),
                        rng.uniform(0.0, math.pi), 0.2, 0.2, -70.0, code=2),)  # fmt: skip
    present = not opt.get("clutter")
    if not present:
        decoys = place_clutter(int(rng.integers(1 << 30)), target[:2], 15, radius=4.0)
        target = (target[0] + 1000.0, *target[1:])
    shadow = {}
    if opt.get("shadow"):
        shadow = dict(shadow_x=target[0] + rng.uniform(-0.1, 0.1),
                      shadow_y=target[1] + rng.uniform(-0.1, 0.1),
                      shadow_angle=rng.uniform(0.0, 2.0 * math.pi))  # fmt: skip
    scene = Scene(seed=int(rng.integers(4)), decoys=decoys, **kw, **shadow)  # cached tiles
    side = opt.get("prior", 1.0) * CAM.fu * 0.4 / O_c[2]
    return scene, R_c, O_c, target, uu, nn, side, motion, scene.code_id, present


# -- the independent renderer (OpenCV) -----------------------------------------------------------


def _outline(d: Decoy) -> np.ndarray:
    """Ground polygon of a decoy: a rectangle's corners, a disc's or an ellipse's outline at
    96 points (their image is then filled as a polygon)."""
    if d.kind not in ("disc", "ellipse"):
        return d.vertices()
    hx, hy = (d.half_x, d.half_x) if d.kind == "disc" else (d.half_x, d.half_y)
    a = np.linspace(0.0, 2.0 * math.pi, 96, endpoint=False)
    c, s = math.cos(d.psi), math.sin(d.psi)
    x, y = hx * np.cos(a), hy * np.sin(a)
    return np.column_stack([d.x + c * x - s * y, d.y + s * x + c * y])


def cv_render(cv2, scene: Scene, R_c, O_c, target, motion, seed: int) -> np.ndarray:
    """The scene drawn by OpenCV: ground of smoothed noise (image space), objects filled at
    8x supersampling and area-averaged, then blur, motion blur, shadow, noise, impulses."""
    rng = np.random.default_rng(seed)
    h, w, ss = int(CAM.height), int(CAM.width), 8
    tex = cv2.GaussianBlur(rng.standard_normal((h, w)).astype(np.float32), (0, 0), 3.0)
    tex = scene.ground_mean + scene.texture_std * tex / max(float(tex.std()), 1e-6)
    rvec, _ = cv2.Rodrigues(np.asarray(R_c).T)
    tvec = -np.asarray(R_c).T @ np.asarray(O_c)

    def fill(points_xy, z, grey, base):
        ground = np.column_stack([points_xy, np.full(len(points_xy), z)])
        proj, _ = cv2.projectPoints(ground, rvec, tvec, K, None)
        big = np.zeros((h * ss, w * ss), np.uint8)
        poly = np.round((proj[:, 0, :] * ss - 0.5) * 16).astype(np.int32)  # 4 fractional bits
        cv2.fillPoly(big, [poly], 255, lineType=cv2.LINE_8, shift=4)
        cover = cv2.resize(big, (w, h), interpolation=cv2.INTER_AREA).astype(np.float32) / 255
        return base + cover * (grey - base)

    img = tex.astype(np.float32)
    for d in scene.decoys:
        img = fill(_outline(d), 0.0, scene.ground_mean + d.contrast, img)
    vt = target_vertices(target, scene.half_size)
    img = fill(vt[:, :2], vt[0, 2], scene.ground_mean + scene.contrast, img)
    if scene.code_id >= 0:
        from estimators.imaging.fiducial import light_cells

        c, s = math.cos(target[3]), math.sin(target[3])
        for cell in light_cells(scene.code_id, scene.half_size):
            xy = cell @ np.array([[c, s], [-s, c]]) + target[:2]
            img = fill(xy, vt[0, 2], scene.ground_mean + scene.code_light, img)
    if scene.shadow_depth > 0:
        ca, sa = math.cos(scene.shadow_angle), math.sin(scene.shadow_angle)
        px, py = scene.shadow_x, scene.shadow_y
        far = 200.0
        half = np.array([(px - sa * far, py + ca * far), (px + sa * far, py - ca * far),
                         (px + sa * far + ca * far, py - ca * far + sa * far),
                         (px - sa * far + ca * far, py + ca * far + sa * far)])  # fmt: skip
        img = fill(half, 0.0, 0.0, np.ones_like(img)) * 0 + img * (
            1.0 - scene.shadow_depth * (1.0 - fill(half, 0.0, 0.0, np.ones_like(img)))
        )
    if scene.blur > 0:
        img = cv2.GaussianBlur(img, (0, 0), scene.blur)
    length = float(np.hypot(*motion))
    if length > 1e-3:
        size = int(2 * math.ceil(length / 2) + 3)
        kern = np.zeros((size * 8, size * 8), np.float32)
        c0 = size * 4
        p0 = (int(round((c0 - 4 * motion[0]) * 16)), int(round((c0 - 4 * motion[1]) * 16)))
        p1 = (int(round((c0 + 4 * motion[0]) * 16)), int(round((c0 + 4 * motion[1]) * 16)))
        cv2.line(kern, p0, p1, 1.0, 1, cv2.LINE_AA, 4)
        kern = cv2.resize(kern, (size, size), interpolation=cv2.INTER_AREA)
        img = cv2.filter2D(img, -1, kern / kern.sum(), borderType=cv2.BORDER_REPLICATE)
    img = img + rng.normal(0.0, scene.noise, img.shape)
    out = np.clip(np.rint(img), 0, 255).astype(np.uint8)
    if scene.salt_pepper > 0:
        u = rng.random(out.shape)
        out[u < scene.salt_pepper / 2] = 0
        out[u > 1 - scene.salt_pepper / 2] = 255
    return out


# -- the measurement ----------------------------------------------------------------------------


def measure(case: str, frames: int, renderer: str, seed: int, cv2=None):
    rng = np.random.default_rng([seed, sum(map(ord, case))])
    hits = wrong = fp = 0
    errors, t_render, t_detect, reasons = [], [], [], Counter()
    for k in range(frames):
        scene, R_c, O_c, target, uu, nn, side, motion, code, present = frame(rng, case, k)
        c0 = time.process_time()
        if renderer == "project":
            img = render(scene, R_c, O_c, target, CAM, k, motion=tuple(motion))
        else:
            img = cv_render(cv2, scene, R_c, O_c, target, motion, seed + k)
        c1 = time.process_time()
        det = detect(img, side, R_vc=level_rotation(R_c), code_id=code)
        c2 = time.process_time()
        t_render.append(c1 - c0)
        t_detect.append(c2 - c1)
        if not present:
            fp += det.detected
            continue
        if not det.detected:
            reasons[_reason_kind(det.reason)] += 1
            continue
        du, dn = np.array(det.u), np.array(det.n)
        err = min(math.sqrt(np.mean((np.roll(du, -j) - uu) ** 2 + (np.roll(dn, -j) - nn) ** 2))
                  for j in range(4))  # fmt: skip
        if err > 3.0:
            wrong += 1
            reasons["wrong object"] += 1
        else:
            hits += 1
            errors.append(err)
    rms = math.sqrt(np.mean(np.square(errors))) if errors else math.nan
    return dict(frames=frames, hits=hits, wrong=wrong, fp=fp, rms=rms,
                render=1e3 * np.median(t_render), detect=1e3 * np.median(t_detect),
                present=present, reasons=reasons)  # fmt: skip


def _reason_kind(reason: str) -> str:
    """A detector's reason without its numbers (so that misses can be counted by kind)."""
    return re.sub(r"\(best confidence [0-9.]+\)|[0-9]+\.[0-9]+ px", "", reason).strip()


def costs(frames: int, seed: int):
    """Median CPU [ms] of render and detect, full frame and with the region of interest."""
    rng = np.random.default_rng([seed, 99])
    full_r, full_d, roi_r, roi_d = [], [], [], []
    from fmus.parts.image_sensor import ImageSensor, RenderParameters

    for k in range(frames):
        _, R_c, O_c, target, _, _ = random_view(rng, cam=CAM)
        scene = Scene(seed=k % 4)  # the texture and noise tiles are cached per seed
        side = CAM.fu * 0.4 / O_c[2]
        c0 = time.process_time()
        img = render(scene, R_c, O_c, target, CAM, k)
        c1 = time.process_time()
        det = detect(img, side, R_vc=level_rotation(R_c))
        c2 = time.process_time()
        full_r.append(c1 - c0)
        full_d.append(c2 - c1)
        if not det.detected:
            continue
        sensor = ImageSensor(RenderParameters(render=1), CAM, scene)
        sensor.previous = det
        moved = (target[0] + 0.002 * O_c[2], target[1], target[2], target[3])  # ~1 px
        from estimators.imaging.detector import read_margin, search_box

        box = search_box(det, side, (480, 640))
        pad = read_margin(side) + 1
        window = (box[0] - pad, box[1] + pad, box[2] - pad, box[3] + pad)
        c0 = time.process_time()
        part = render(scene, R_c, O_c, moved, CAM, k + 1, window)
        c1 = time.process_time()
        again = detect(part, side, R_vc=level_rotation(R_c), previous=det, full_search=False)
        c2 = time.process_time()
        if again.detected:
            roi_r.append(c1 - c0)
            roi_d.append(c2 - c1)
    med = lambda v: 1e3 * float(np.median(v))  # noqa: E731
    return med(full_r), med(full_d), med(roi_r), med(roi_d), len(roi_r)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=200)
    ap.add_argument("--renderer", choices=["project", "opencv", "both"], default="both")
    ap.add_argument("--seed", type=int, default=26)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "RESULTS_detection.md"))
    ap.add_argument("--cases", default="", help="only the cases whose name contains this")
    ap.add_argument("--no-costs", action="store_true", help="skip the cost table")
    args = ap.parse_args(argv)
    renderers = ["project", "opencv"] if args.renderer == "both" else [args.renderer]
    cv2 = None
    if "opencv" in renderers:
        import cv2  # noqa: F811
    lines = [
        "# Detection benchmark (estimators.imaging.detector)",
        "",
        f"Command: `python benchmarks/bench_detection.py --frames {args.frames} "
        f"--renderer {args.renderer} --seed {args.seed}`",
        f"Machine: {platform.machine()}, 2 cores shared with other agents, Python "
        f"{platform.python_version()}, numpy {np.__version__}"
        + (f", OpenCV {cv2.__version__}" if cv2 else "") + f"; load average at the start "
        f"{os.getloadavg()[0]:.1f}.",
        "",
        "Detected: right object (vertex RMS <= 3 px from the exact projection); wrong: a "
        "detection farther; false positives: detections with no target in the image. Times: "
        "median CPU per frame (render = the renderer of the row, detect = full frame).",
        "",
        "| case | renderer | frames | detected | wrong object | false positives | vertex RMS [px] "
        "| render [ms] | detect [ms] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    misses = []
    for case in [c for c in CASES if args.cases in c]:
        for r in renderers:
            m = measure(case, args.frames, r, args.seed, cv2)
            n = m["frames"]
            det = f"{100 * m['hits'] / n:.1f} %" if m["present"] else ""
            wrong = f"{100 * m['wrong'] / n:.1f} %" if m["present"] else ""
            fp = "" if m["present"] else f"{100 * m['fp'] / n:.1f} %"
            rms = f"{m['rms']:.3f}" if m["present"] else ""
            row = (f"| {case} | {r} | {n} | {det} | {wrong} | {fp} | {rms} | "
                   f"{m['render']:.2f} | {m['detect']:.2f} |")  # fmt: skip
            print(row, flush=True)
            lines.append(row)
            if m["reasons"]:
                top = ", ".join(f"{k} {v}" for k, v in m["reasons"].most_common(4))
                print(f"    misses: {top}", flush=True)
                misses.append(f"| {case} | {r} | {top} |")
    if misses:
        lines += ["", "Misses by the detector's reason (the four most frequent):", "",
                  "| case | renderer | reasons (frames) |", "|---|---|---|", *misses]
    if args.no_costs:
        print("\n".join(lines[-len(misses) - 2:]))
        if args.out != "-":
            Path(args.out).write_text("\n".join(lines) + "\n")
        return 0
    fr, fd, rr, rd, count = costs(args.frames, args.seed)
    lines += [
        "",
        "Cost of the project's render + detect, base scene (median CPU per 640 x 480 frame):",
        "",
        "| | render [ms] | detect [ms] | total [ms] |",
        "|---|---|---|---|",
        f"| full frame | {fr:.2f} | {fd:.2f} | {fr + fd:.2f} |",
        f"| region of interest ({count} frames) | {rr:.2f} | {rd:.2f} | {rr + rd:.2f} |",
    ]
    print("\n".join(lines[-6:]))
    if args.out != "-":
        Path(args.out).write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
