"""The paper mission with the rendering camera: acceptance, detection quality and speed.

Runs (unless ``--no-run``) ``configs/paper_ideal.yaml`` (geometric camera, the sensors
paper_rendered.yaml has), ``paper_rendered.yaml`` and ``decoys.yaml`` into ``--out/<name>``
and reports for each: the process CPU time and wall time of ``python -m quadtrack.cli run``
and their real-time factors (simulated 120 s over
each), the tracking acceptance from metrics.json (phases, ``in_view_share_settled``,
``horizontal_error_rms_settled`` against the geometric run's), and, for the rendering runs,
the detection against the exact projection: every recorded frame's detected vertices
against :class:`fmus.camera.CameraModel` with ``render: 0`` on the recorded poses
(interpolated to the frame's time), the frames with a vertex more than 3 px off (a wrong object),
the frames with a decoy's centre in the image and those detected on a decoy (a detection more
than 3 px off the target whose centre is within a target side of a decoy's projected centre,
and nearer to it than to the target's)::

    python benchmarks/bench_rendered_mission.py [--out /tmp/rendered] [--no-run]

The machine is shared with other agents: CPU times are the fairer measure of speed.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from benchmarks.bench_detection_altitude import vertex_errors  # noqa: E402
from fmus.camera import CameraModel  # noqa: E402

RUNS = ("paper_ideal", "paper_rendered", "decoys")
POSE = {n: f"uav.{n}" for n in ("x", "y", "z", "phi", "theta", "psi")}
POSE.update({n: f"target.{n}" for n in ("xt", "yt", "zt", "psit")})


def run(name: str, out: Path) -> dict:
    """Run one config; CPU (children's user + system) and wall time [s]."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    cmd = [sys.executable, "-m", "quadtrack.cli", "run", f"configs/{name}.yaml"]
    subprocess.run([*cmd, "--out", str(out), "--quiet"], cwd=ROOT, env=env, check=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"cpu": cpu, "wall": wall}


def detection_quality(folder: Path) -> dict:
    """Detected vertices against the exact projection on the recorded poses."""
    from fmpy.util import read_csv

    result = read_csv(str(folder / "result.csv"))
    values = json.loads((folder / "run.json").read_text())["component_values"]["camera"]
    known = {v.name for v in CameraModel.VARIABLES}
    values = {k: v for k, v in values.items() if k in known}
    rendered = CameraModel(**values)
    rendered.initialize()
    for name in ("xt", "yt", "psit"):  # the decoys' anchor, as the run's camera had it
        rendered.set(name, float(result[f"camera.scene_{name}0"][-1]))
    rendered.place_decoys()
    decoys = np.array([(d.x, d.y, 0.0) for d in rendered._sensor.scene.decoys]).reshape(-1, 3)
    exact = CameraModel(**{**values, "render": 0, "pixel_noise": 0.0})
    frames = result["camera.frame"].astype(int)
    t = result["time"]
    errors, wrong, decoy_frames, detected, count = [], 0, 0, 0, 0
    shift_count = [0, 0, 0, 0]
    in_view = missed = false = on_decoy = 0
    columns = {name: result[column] for name, column in POSE.items()}
    columns["psi"], columns["psit"] = np.unwrap(columns["psi"]), np.unwrap(columns["psit"])
    for k in np.unique(frames):
        t_frame = t[0] + k / exact.frame_rate
        row = int(np.clip(np.searchsorted(t, t_frame), 0, len(t) - 1))
        if frames[row] != k:
            continue
        for name, column in columns.items():  # the pose at the frame's time, interpolated
            exact.set(name, float(np.interp(t_frame, t, column)))
        exact.initialize()
        count += 1
        rc, oc = exact.pose()
        du = dn = np.zeros(0)
        if len(decoys):
            cp = (decoys - np.asarray(oc)) @ np.asarray(rc)
            du = exact.kx * exact.f * cp[:, 0] / cp[:, 2] + exact.u0
            dn = exact.ky * exact.f * cp[:, 1] / cp[:, 2] + exact.n0
            inside = (cp[:, 2] > 0) & (du >= 0) & (du <= exact.width) & (dn >= 0)
            decoy_frames += bool(np.any(inside & (dn <= exact.height)))
        found = bool(result["camera.detected"][row])
        off_target = True
        if found and exact.visible:
            ue = np.array([getattr(exact, f"u{i}") for i in range(1, 5)])
            ne = np.array([getattr(exact, f"n{i}") for i in range(1, 5)])
            u = np.array([result[f"camera.u{i}"][row] for i in range(1, 5)])
            n = np.array([result[f"camera.n{i}"][row] for i in range(1, 5)])
            off_target = vertex_errors(u, n, ue, ne)[0].max() > 3.0
        if found and off_target and len(decoys):
            # a detection whose centre is within a target side of a decoy's projected centre
            # and farther from the target's: on a decoy
            cu = np.mean([result[f"camera.u{i}"][row] for i in range(1, 5)])
            cn = np.mean([result[f"camera.n{i}"][row] for i in range(1, 5)])
            side = exact.kx * exact.f * 2.0 * exact.half_size / max(oc[2], 1e-6)
            to_decoy = float(np.min(np.hypot(du - cu, dn - cn)))
            tu = np.mean([getattr(exact, f"u{i}") for i in range(1, 5)])
            tn = np.mean([getattr(exact, f"n{i}") for i in range(1, 5)])
            if to_decoy < side and to_decoy < np.hypot(tu - cu, tn - cn):
                on_decoy += 1
        in_view += exact.visible
        missed += exact.visible and not found
        false += found and not exact.visible
        if not found or not exact.visible:
            continue
        detected += 1
        u = np.array([result[f"camera.u{i}"][row] for i in range(1, 5)])
        n = np.array([result[f"camera.n{i}"][row] for i in range(1, 5)])
        ue = np.array([getattr(exact, f"u{i}") for i in range(1, 5)])
        ne = np.array([getattr(exact, f"n{i}") for i in range(1, 5)])
        e, best = vertex_errors(u, n, ue, ne)
        shift_count[best] += 1
        if e.max() > 3.0:
            wrong += 1
        else:
            errors.extend(e)
    e = np.asarray(errors)
    return {
        "frames": count,
        "target_in_view": in_view,
        "detected_with_target_in_view": detected,
        "missed_with_target_in_view": missed,
        "detected_without_target_in_view": false,
        "wrong_object_frames": wrong,
        "frames_with_a_decoy_in_view": decoy_frames,
        "frames_detected_on_a_decoy": on_decoy,
        "vertex_error_rms_px": float(np.sqrt(np.mean(e**2))) if len(e) else None,
        "vertex_error_max_px": float(e.max()) if len(e) else None,
        "frames_by_cyclic_shift_of_the_order": shift_count,
        "note": "exact projection of the pose interpolated to the frame time k / frame_rate",
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="/tmp/rendered_mission")
    parser.add_argument("--no-run", action="store_true", help="only analyse the run folders")
    args = parser.parse_args(argv)
    out = Path(args.out)
    report = {}
    for name in RUNS:
        folder = out / name
        entry = run(name, folder) if not args.no_run else {}
        info = json.loads((folder / "run.json").read_text())
        metrics = json.loads((folder / "metrics.json").read_text())
        simulated = float(info["simulated_time"])
        if entry:
            entry["real_time_factor_cpu"] = simulated / entry["cpu"]
            entry["real_time_factor_wall"] = simulated / entry["wall"]
        entry["run_json_real_time_factor"] = info["real_time_factor"]
        entry["metrics"] = {k: metrics[k] for k in ("phases", "in_view_share_settled",
                            "horizontal_error_rms_settled", "losses", "t_lock")}  # fmt: skip
        if name != "paper_ideal":
            entry["detection"] = detection_quality(folder)
        report[name] = entry
    geometric = report["paper_ideal"]["metrics"]["horizontal_error_rms_settled"]
    for entry in report.values():
        entry["settled_error_vs_geometric"] = (
            entry["metrics"]["horizontal_error_rms_settled"] / geometric
        )
    print(json.dumps(report, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
