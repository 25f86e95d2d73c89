"""The paper mission's speed: co-simulation, in-process floor, libcosim and fmpy's SSP loop.

    python benchmarks/bench_mission.py [--repeat 3] [--stop 120] [--out benchmarks/RESULTS.md]
    python benchmarks/bench_mission.py --costs-only [--costs-stop 20]

Measures (each a median of ``--repeat`` runs, each run in a fresh process so that every
figure includes the same start-up and no run warms another's caches):

1. ``configs/paper.yaml`` (all six FMUs at 1 ms) and ``configs/paper_multirate.yaml``
   (natural rates) through ``quadtrack run``'s engine: wall time of the loop and real-time
   factor; the multi-rate trajectories against the all-1 ms ones.
2. The same two with every project model as an in-process slave (no FMI;
   ``orchestrator.run(..., in_process=True)``): the floor, and the ratio co-simulation /
   in-process.
3. The exported SSP of each in libcosim (in line: ``numWorkerThreads="0"``; and with its
   default thread pool) and, for reference, ``fmpy.ssp.simulate_ssp`` on a shorter run
   (it sets one value per call and is slow): ratios against ours.
4. A profile of the hot path (cProfile, 20 s of the multi-rate mission), as text.
5. The per-step cost table (printed first; ``--costs-only`` prints it alone): the master's
   loop, the FMI crossings and each model in us per tick, through the FMUs and in process
   (:func:`step_costs`).

Writes the results as Markdown to ``--out``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import textwrap
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CONFIGS = {"all at 1 ms": "configs/paper.yaml", "multi-rate": "configs/paper_multirate.yaml"}

_CHILD = textwrap.dedent(
    """
    import json, sys, time
    mode, config, stop = sys.argv[1], sys.argv[2], float(sys.argv[3])
    if mode in ("cosim", "inprocess"):
        from quadtrack import load
        from quadtrack import simulate
        system = load(config, stop=stop)
        started, cpu = time.perf_counter(), time.process_time()
        result, info = simulate(system, in_process=mode == "inprocess")
        wall = time.perf_counter() - started
        out = {"wall": wall, "loop": info["wall_time"] - info["setup_wall_time"],
               "cpu": time.process_time() - cpu, "ticks": info["ticks_done"],
               "which": info["loop"], "profile": info.get("loop_profile")}
    elif mode == "libcosim":
        from libcosimpy.CosimExecution import CosimExecution
        started = time.perf_counter()
        execution = CosimExecution.from_ssp_file(config)
        n = int(round(stop / 0.001))
        loop, cpu = time.perf_counter(), time.process_time()
        assert execution.step(n), "libcosim step failed"
        out = {"wall": time.perf_counter() - started, "loop": time.perf_counter() - loop,
               "cpu": time.process_time() - cpu}
        result = None
    elif mode == "fmpy-ssp":
        from fmpy.ssp.simulation import simulate_ssp
        started = time.perf_counter()
        simulate_ssp(config, stop_time=stop, step_size=0.001)
        out = {"wall": time.perf_counter() - started}
        result = None
    if result is not None and len(sys.argv) > 4:
        import numpy as np
        np.save(sys.argv[4], result)
    print("RESULT " + json.dumps(out))
    sys.stdout.flush()
    """
)


def child(mode: str, config: str, stop: float, save: str | None = None,
          profile: bool = False) -> dict:  # fmt: skip
    """One run in a fresh process; ``profile``: with the compiled loop's timings
    (``COSIM_LOOP_PROFILE=1``, ``out["profile"]``)."""
    args = [sys.executable, "-c", _CHILD, mode, config, str(stop)] + ([save] if save else [])
    env = dict(os.environ, COSIM_LOOP_PROFILE="1") if profile else None
    done = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=3600,
                          env=env)  # fmt: skip
    for line in done.stdout.splitlines():
        if line.startswith("RESULT "):
            return json.loads(line[7:])
    raise RuntimeError(f"{mode} {config} failed:\n{done.stderr[-2000:]}")


def median_of(repeat: int, mode: str, config: str, stop: float, key: str = "wall") -> float:
    return statistics.median(child(mode, config, stop)[key] for _ in range(repeat))


def medians(repeat: int, mode: str, config: str, stop: float) -> tuple[float, float]:
    """Median loop wall time and median CPU time (``time.process_time`` of the process over
    the simulation: for ours with instantiation and initialization, for libcosim the step
    call, every thread) of ``repeat`` fresh runs."""
    runs = [child(mode, config, stop) for _ in range(repeat)]
    return (
        statistics.median(r["loop"] for r in runs),
        statistics.median(r["cpu"] for r in runs),
    )


def export(config: str, folder: Path, inline: bool) -> str:
    """The config as SSP; ``inline`` sets libcosim's worker threads to 0 (no thread pool)."""
    from quadtrack.project import export_ssp

    path = folder / f"{Path(config).stem}{'_inline' if inline else ''}.ssp"
    export_ssp(ROOT / config, path)
    if inline:
        patched = path.with_suffix(".tmp")
        with zipfile.ZipFile(path) as src, zipfile.ZipFile(patched, "w") as dst:
            for item in src.infolist():
                data = src.read(item.filename)
                if item.filename == "SystemStructure.ssd":
                    data = data.replace(
                        b"<osp:FixedStepAlgorithm ",
                        b'<osp:FixedStepAlgorithm numWorkerThreads="0" ',
                    )
                dst.writestr(item, data)
        os.replace(patched, path)
    return str(path)


def step_costs(config: str, stop: float) -> list[str]:
    """The per-step cost table of ``config``: one run through the FMUs and one in process,
    each timed by the compiled loop (``COSIM_LOOP_PROFILE=1``), in microseconds per tick.

    Per component: its sets and gets (through the FMUs: the FMI crossings into pythonfmu's
    wrapper and the adapter's conversions; in process: the copies to and from the model's
    attributes) and its steps (through the FMUs: the crossing of ``doStep`` and the model;
    in process: the model alone, its input check included). The model's own cost is the
    in-process step; the crossing of ``doStep`` is the difference. The master's loop is
    the loop's wall time outside every call of a component (pulls, schedule, NaN checks,
    returns to Python for the recorder), the recording being part of it."""
    runs = {mode: child(mode, config, stop, profile=True) for mode in ("cosim", "inprocess")}
    for mode, run in runs.items():
        if not run.get("profile"):
            raise RuntimeError(f"{mode}: no loop profile ({run.get('which')}): the compiled "
                               "loop did not run")  # fmt: skip

    def per_tick(run, seconds):
        return seconds / run["ticks"] * 1e6

    def inside(run):
        nodes = run["profile"]["nodes"].values()
        return sum(v["set_s"] + v["step_s"] + v["get_s"] for v in nodes)

    fmu, own = runs["cosim"], runs["inprocess"]
    rows = (("master: the whole loop", lambda r: r["loop"]),
            ("master: the compiled loop outside the components' calls (pulls, schedule, NaN "
             "checks)", lambda r: r["profile"]["run_s"] - inside(r)),
            ("master: between the compiled stretches (recorder, observers, manipulators)",
             lambda r: r["loop"] - r["profile"]["run_s"]))  # fmt: skip
    lines = [
        f"Per-step cost of `{config}` ({stop:g} s; us per 1 ms tick, wall clock; load "
        f"{os.getloadavg()[0]:.1f}):",
        "",
        "| part | through the FMUs | in process | FMI crossing (difference) |",
        "|---|---|---|---|",
        *(f"| {label} | {per_tick(fmu, of(fmu)):.1f} | {per_tick(own, of(own)):.1f} | |"
          for label, of in rows),  # fmt: skip
    ]
    total_crossing = 0.0
    for name, a in fmu["profile"]["nodes"].items():
        b = own["profile"]["nodes"][name]
        io_a, io_b = per_tick(fmu, a["set_s"] + a["get_s"]), per_tick(own, b["set_s"] + b["get_s"])
        step_a, step_b = per_tick(fmu, a["step_s"]), per_tick(own, b["step_s"])
        total_crossing += io_a - io_b + step_a - step_b
        lines.append(f"| {name}: sets and gets | {io_a:.1f} | {io_b:.1f} | {io_a - io_b:.1f} |")
        lines.append(f"| {name}: steps ({a['steps']} of them) | {step_a:.1f} | {step_b:.1f} | "
                     f"{step_a - step_b:.1f} |")  # fmt: skip
    lines += [f"| every FMI crossing | | | {total_crossing:.1f} |", ""]
    return lines


def compare_trajectories(folder: Path, stop: float) -> dict:
    import numpy as np

    a, b = folder / "all.npy", folder / "multi.npy"
    child("cosim", CONFIGS["all at 1 ms"], stop, str(a))
    child("cosim", CONFIGS["multi-rate"], stop, str(b))
    ra, rb = np.load(a), np.load(b)
    n = min(len(ra), len(rb))
    diff = {
        axis: float(np.max(np.abs(ra[f"uav.{axis}"][:n] - rb[f"uav.{axis}"][:n]))) for axis in "xyz"
    }
    from quadtrack.mission.metrics import mission_metrics

    ma, mb = mission_metrics(ra[:n]), mission_metrics(rb[:n])
    diff["rms_all"] = ma["horizontal_error_rms_settled"]
    diff["rms_multi"] = mb["horizontal_error_rms_settled"]
    return diff


def profile(stop: float = 20.0) -> str:
    code = textwrap.dedent(
        f"""
        import cProfile, pstats, io, os, sys
        from quadtrack import run
        profiler = cProfile.Profile()
        profiler.enable()
        run("{CONFIGS["multi-rate"]}", stop={stop})
        profiler.disable()
        out = io.StringIO()
        pstats.Stats(profiler, stream=out).sort_stats("tottime").print_stats(20)
        print(out.getvalue())
        sys.stdout.flush()
        os._exit(0)
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=3600
    )
    text = done.stdout
    start = text.find("ncalls")
    return text[start:].rstrip() if start >= 0 else done.stderr[-2000:]


def machine() -> str:
    cpu = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (
        f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, "
        f"{platform.system()} {platform.release()}"
    )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--stop", type=float, default=120.0)
    parser.add_argument(
        "--fmpy-stop",
        type=float,
        default=2.0,
        help="simulated seconds for fmpy.ssp.simulate_ssp (slow)",
    )
    parser.add_argument("--no-libcosim", action="store_true")
    parser.add_argument("--costs-stop", type=float, default=20.0,
                        help="simulated seconds of the per-step cost table's runs")
    parser.add_argument("--costs-only", action="store_true",
                        help="print the per-step cost table only (nothing written)")
    parser.add_argument("--out", default=str(ROOT / "benchmarks" / "RESULTS.md"))
    parser.add_argument(
        "--rows", default=None, help="JSON lines of rows measured before: skip those measurements"
    )
    args = parser.parse_args(argv)
    stop, repeat = args.stop, args.repeat
    costs = [line for config in CONFIGS.values() for line in step_costs(config, args.costs_stop)]
    print("\n".join(costs), flush=True)
    if args.costs_only:
        return 0
    rows = []
    if args.rows:
        rows = [json.loads(line) for line in Path(args.rows).read_text().splitlines() if line]
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for label, config in CONFIGS.items():
            if any(r["label"] == label for r in rows):
                continue
            ours, ours_cpu = medians(repeat, "cosim", config, stop)
            floor, floor_cpu = medians(repeat, "inprocess", config, stop)
            row = {
                "label": label,
                "ours": ours,
                "ours_cpu": ours_cpu,
                "rtf": stop / ours,
                "inprocess": floor,
                "inprocess_cpu": floor_cpu,
                "ratio": ours / floor,
            }
            if not args.no_libcosim:
                inline = export(config, folder, inline=True)
                pooled = export(config, folder, inline=False)
                row["libcosim_inline"], row["libcosim_inline_cpu"] = medians(
                    repeat, "libcosim", inline, stop
                )
                row["libcosim_pool"], row["libcosim_pool_cpu"] = medians(
                    repeat, "libcosim", pooled, stop
                )
                try:
                    short = child("fmpy-ssp", pooled, args.fmpy_stop)["wall"]
                    row["fmpy_ssp_per_s"] = f"{short / args.fmpy_stop:.2f}"
                except RuntimeError as error:  # reported, not fatal: it is for reference
                    last = str(error).strip().splitlines()[-1]
                    row["fmpy_ssp_per_s"] = f"failed ({last})"
            rows.append(row)
            print(json.dumps(row), flush=True)
        trajectories = compare_trajectories(folder, stop)
    text = profile()

    lines = [
        "# Benchmark results: the paper mission",
        "",
        f"Command: `python benchmarks/bench_mission.py --repeat {repeat} --stop {stop:g}`  ",
        f"Machine: {machine()}  ",
        f"Each figure is the median of {repeat} runs, each in a fresh process. Wall times are "
        "of the simulation loop (loading and initialization excluded) for all three.",
        "",
        "CPU time of each (``time.process_time`` of the process: ours over ``simulate``, with "
        "instantiation and initialization; libcosim over its step call, every thread):",
        "",
        "| CPU [s] | ours | in-process | libcosim in line | libcosim thread pool |",
        "|---|---|---|---|---|",
        *(
            f"| {r['label']} | {r['ours_cpu']:.2f} | {r['inprocess_cpu']:.2f} | "
            f"{r.get('libcosim_inline_cpu', float('nan')):.2f} | "
            f"{r.get('libcosim_pool_cpu', float('nan')):.2f} |"
            for r in rows
        ),
        "",
        f"| {stop:g} s of the mission | ours [s] | real-time factor | in-process [s] | "
        "ours / in-process | libcosim in line [s] | ours / libcosim in line | "
        "libcosim thread pool [s] | libcosim pool / ours | fmpy simulate_ssp [s per s] |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lc, lp, ours = r.get("libcosim_inline"), r.get("libcosim_pool"), r["ours"]
        cells = (
            ["-"] * 5
            if lc is None
            else [
                f"{lc:.2f}",
                f"{ours / lc:.2f}",
                f"{lp:.2f}",
                f"{lp / ours:.1f}",
                r["fmpy_ssp_per_s"],
            ]
        )
        lines.append(
            f"| {r['label']} | {ours:.2f} | {r['rtf']:.1f}x | {r['inprocess']:.2f} | "
            f"{r['ratio']:.2f} | " + " | ".join(cells) + " |"
        )
    lines += [
        "",
        "## Per-step cost: master, FMI crossings, each model",
        "",
        *costs,
        "## Multi-rate against all at 1 ms",
        "",
        f"Largest UAV position difference over {stop:g} s: x {trajectories['x']:.3f} m, "
        f"y {trajectories['y']:.3f} m, z {trajectories['z']:.3f} m. Horizontal tracking error "
        f"after 20 s of tracking (RMS): {trajectories['rms_all']:.4f} m (all at 1 ms) against "
        f"{trajectories['rms_multi']:.4f} m (multi-rate).",
        "",
        "## Where the time goes (cProfile, 20 s of the multi-rate mission)",
        "",
        "```",
        text,
        "```",
        "",
    ]
    Path(args.out).write_text("\n".join(lines))
    print(f"written to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
