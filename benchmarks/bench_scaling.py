"""How the cost per tick grows with the system: N copies of the mission's UAV chain and N
foreign C FMUs, ours against libcosim in line, on the same exported SSP.

    python benchmarks/bench_scaling.py [--n 1 2 4 8 16 32] [--repeat 3] [--stop 1]
        [--out benchmarks/RESULTS_scaling.md] [--plot benchmarks/scaling.png]

Two systems for each N:

* **mission x N**: N copies of ``configs/paper_ideal.yaml``'s six components (plant,
  target, camera, vision, guidance, controller: the UAV chain on the idealized sensors,
  so that a copy is the same six FMUs whatever the realistic suite adds), each copy wired
  and recorded as the paper's (its system parameters bound per copy), all at 1 ms;
* **CGain x N**: a chain of N ``CGain`` FMUs (tests/helpers/master_fmus.py: a C FMU, not
  pythonfmu: nearly free to call), ``y_i -> u_(i+1)``, the last ``y`` recorded.

Each system is exported once (``quadtrack export-ssp``'s writer) and run from that SSP by
ours (``quadtrack run FILE.ssp``'s path: the compiled loop; and, for reference, the Python
loop) and by libcosim with ``numWorkerThreads="0"`` (in line, ``orchestrator/interop.py``'s
libcosimpy), each run a fresh process, the median of ``--repeat``; cost per tick = the
loop's wall time (CPU beside it) / ticks. The master's own overhead per component is
measured in one more run of ours with ``COSIM_LOOP_PROFILE=1``: the loop's wall time less
the time inside every FMU call (sets, steps, gets), per tick and component. libcosim's
recording differs (its runs have no observer; ours record every 10 ms as the paper does).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import textwrap
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

_CHILD = textwrap.dedent(
    """
    import json, os, sys, time
    tool, ssp, stop = sys.argv[1], sys.argv[2], float(sys.argv[3])
    if tool == "libcosim":
        from libcosimpy.CosimExecution import CosimExecution
        execution = CosimExecution.from_ssp_file(ssp)
        n = int(round(stop / 0.001))
        assert execution.step(1), "libcosim step failed"  # its initialization: not timed
        loop, cpu = time.perf_counter(), time.process_time()
        assert execution.step(n - 1), "libcosim step failed"
        out = {"loop": time.perf_counter() - loop, "cpu": time.process_time() - cpu,
               "ticks": n - 1}
    else:
        from orchestrator.engine.observers import Observer
        from quadtrack.project import load, simulate

        class Clock(Observer):  # the CPU time of the loop alone (not the setup)
            def simulation_initialized(self, tick):
                self.started = time.process_time()

            def simulation_ended(self, tick, failure):
                self.cpu = time.process_time() - self.started

        clock = Clock()
        system = load(ssp, stop=stop)
        result, info = simulate(system, loop=tool, observers=[clock])
        out = {"loop": info["wall_time"] - info["setup_wall_time"], "ticks": info["ticks_done"],
               "cpu": clock.cpu, "which": info["loop"], "profile": info.get("loop_profile")}
    print("RESULT " + json.dumps(out))
    sys.stdout.flush()
    os._exit(0)  # no teardown of hundreds of instances: not part of the measure
    """
)


def _rename(text: str, prefix: str) -> str:
    """``uav.x -> camera.x`` with every component named ``<prefix><component>``."""
    return re.sub(r"(?<![\w.])([A-Za-z_]\w*)\.", lambda m: f"{prefix}{m[1]}.", text)


MISSION = "paper_ideal.yaml"


def mission_copies(n: int) -> dict:
    """``configs/paper_ideal.yaml`` resolved, its components, connections, system parameters and
    record repeated ``n`` times (copy ``i`` named ``m<i>_<component>``)."""
    from quadtrack.project import load

    resolved = load(str(ROOT / "configs" / MISSION)).resolved
    out = {"experiment": dict(resolved["experiment"]), "components": {}, "connections": [],
           "parameters": {}, "record": {"interval": resolved["record"]["interval"],
                                         "variables": []}}  # fmt: skip
    for i in range(n):
        prefix = f"m{i}_"
        for name, spec in resolved["components"].items():
            out["components"][prefix + name] = spec
        for conn in resolved["connections"]:
            if isinstance(conn, str):
                out["connections"].append(_rename(conn, prefix))
            else:
                out["connections"].append({**conn, "from": _rename(conn["from"], prefix),
                                           "to": _rename(conn["to"], prefix)})  # fmt: skip
        for name, spec in resolved.get("parameters", {}).items():
            binds = [_rename(b, prefix) if isinstance(b, str) else {**b, "to": _rename(
                b["to"], prefix)} for b in spec["bind"]]  # fmt: skip
            out["parameters"][prefix + name] = {**spec, "bind": binds}
        out["record"]["variables"] += [_rename(v, prefix) for v in resolved["record"]
                                       ["variables"]]  # fmt: skip
    return out


def cgain_chain(n: int) -> dict:
    from tests.helpers.master_fmus import build_test_fmus

    fmu = str(build_test_fmus()["CGain"])
    return {
        "experiment": {"stop": 1.0, "step": 0.001},
        "components": {f"g{i}": {"fmu": fmu, "parameters": {"k": 1.0 + 1e-6}} for i in range(n)},
        "connections": [f"g{i}.y -> g{i + 1}.u" for i in range(n - 1)],
        "record": {"interval": 0.01, "variables": [f"g{n - 1}.y"]},
    }


def export(config: dict, path: Path) -> str:
    """``config`` as an SSP whose algorithm runs in line in libcosim (no thread pool)."""
    from quadtrack.project import export_ssp

    export_ssp(config, path)
    patched = path.with_suffix(".tmp")
    with zipfile.ZipFile(path) as src, zipfile.ZipFile(patched, "w") as dst:
        for item in src.infolist():
            data = src.read(item.filename)
            if item.filename == "SystemStructure.ssd":
                data = data.replace(b"<osp:FixedStepAlgorithm ",
                                    b'<osp:FixedStepAlgorithm numWorkerThreads="0" ')  # fmt: skip
            dst.writestr(item, data)
    os.replace(patched, path)
    return str(path)


def child(tool: str, ssp: str, stop: float, profile: bool = False) -> dict:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    env.pop("COSIM_LOOP", None)
    if profile:
        env["COSIM_LOOP_PROFILE"] = "1"
    done = subprocess.run([sys.executable, "-c", _CHILD, tool, ssp, str(stop)], cwd=ROOT,
                          env=env, capture_output=True, text=True, timeout=7200)  # fmt: skip
    for line in done.stdout.splitlines():
        if line.startswith("RESULT "):
            return json.loads(line[7:])
    raise RuntimeError(f"{tool} {ssp} failed:\n{done.stderr[-2000:]}")


def overhead(profile: dict, ticks: int, n: int) -> float:
    """The loop's wall time outside every FMU call, per tick and component [us]."""
    inside = sum(v["set_s"] + v["step_s"] + v["get_s"] for v in profile["nodes"].values())
    return (profile["run_s"] - inside) / ticks / n * 1e6


def measure(label: str, ssp: str, n: int, stop: float, repeat: int, components: int) -> dict:
    row = {"system": label, "n": n, "components": components}
    runs: dict[str, list] = {"compiled": [], "python": [], "libcosim": []}
    for _ in range(repeat):  # alternated, so that a change of load hits each alike
        for tool in runs:
            runs[tool].append(child(tool, ssp, stop))
    for tool, results in runs.items():
        row[f"{tool}_us"] = statistics.median(r["loop"] / r["ticks"] * 1e6 for r in results)
        row[f"{tool}_cpu_us"] = statistics.median(r["cpu"] / r["ticks"] * 1e6 for r in results)
    profiled = child("compiled", ssp, stop, profile=True)
    row["overhead_us"] = overhead(profiled["profile"], profiled["ticks"], components)
    row["load"] = os.getloadavg()[0]
    return row


def table(rows: list[dict]) -> list[str]:
    lines = ["| system | N | ours [us/tick] (CPU) | libcosim in line [us/tick] (CPU) | "
             "ours / libcosim | ours, Python loop [us/tick] | ours per component [us] | "
             "master overhead per component [us] | load |",
             "|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for r in rows:
        lines.append(
            f"| {r['system']} | {r['n']} | {r['compiled_us']:.1f} ({r['compiled_cpu_us']:.1f}) "
            f"| {r['libcosim_us']:.1f} ({r['libcosim_cpu_us']:.1f}) | "
            f"{r['compiled_us'] / r['libcosim_us']:.2f} | {r['python_us']:.1f} | "
            f"{r['compiled_us'] / r['components']:.2f} | "
            f"{r['overhead_us']:.3f} | {r['load']:.1f} |"
        )
    return lines


def plot(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    for column, system in enumerate(("mission", "CGain")):
        chosen = [r for r in rows if r["system"] == system]
        n = [r["n"] for r in chosen]
        for row, (suffix, what) in enumerate((("_us", "wall time"), ("_cpu_us", "CPU time"))):
            ax = axes[row][column]
            for key, label, style in (("compiled", "ours (compiled loop)", "o-"),
                                      ("python", "ours (Python loop)", "s--"),
                                      ("libcosim", "libcosim in line", "^-")):  # fmt: skip
                ax.plot(n, [r[key + suffix] for r in chosen], style, label=label)
            ax.set_xscale("log", base=2)
            ax.set_yscale("log")
            ax.set_xlabel("N")
            ax.set_ylabel(f"{what} per 1 ms tick [us]")
            kind = "UAV chains (6 FMUs each)" if system == "mission" else "CGain (C FMUs)"
            ax.set_title(f"{system}: N {kind}, {what}", fontsize=10)
            ax.grid(True, which="both", alpha=0.3)
            ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, nargs="+", default=[1, 2, 4, 8, 16, 32])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--stop", type=float, default=1.0, help="simulated seconds (mission)")
    parser.add_argument("--cgain-stop", type=float, default=20.0)
    parser.add_argument("--systems", nargs="+", default=["mission", "CGain"])
    parser.add_argument("--out", default=str(ROOT / "benchmarks" / "RESULTS_scaling.md"))
    parser.add_argument("--plot", default=str(ROOT / "benchmarks" / "scaling.png"))
    parser.add_argument("--rows", default=None, help="JSON lines of rows: append to them")
    args = parser.parse_args(argv)
    rows = []
    if args.rows and Path(args.rows).exists():
        rows = [json.loads(line) for line in Path(args.rows).read_text().splitlines() if line]
    makers = {"mission": (mission_copies, args.stop), "CGain": (cgain_chain, args.cgain_stop)}
    with tempfile.TemporaryDirectory(prefix="bench_scaling_") as tmp:
        for system in args.systems:
            make, stop = makers[system]
            for n in args.n:
                if any(r["system"] == system and r["n"] == n for r in rows):
                    continue
                config = make(n)
                ssp = export(config, Path(tmp) / f"{system}_{n}.ssp")
                row = measure(system, ssp, n, stop, args.repeat, len(config["components"]))
                rows.append(row)
                print(json.dumps(row), flush=True)
                if args.rows:
                    with open(args.rows, "a") as stream:
                        stream.write(json.dumps(row) + "\n")
    lines = [f"Command: `python benchmarks/bench_scaling.py --n {' '.join(map(str, args.n))} "
             f"--repeat {args.repeat} --stop {args.stop:g}`", "", *table(rows), ""]  # fmt: skip
    Path(args.out).write_text("\n".join(lines))
    plot(rows, Path(args.plot))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
