"""Mutation testing (mutmut 3) of the modules whose one-line errors would give wrong science
or lost data: prints the score per module and the surviving mutants (docs/testing.md).

    python tools/mutation.py                     # every module of MODULES (hours)
    python tools/mutation.py fmus/kernels/smc.py # one or more of them
    python tools/mutation.py --list              # the modules and the tests run on each

Each module is mutated in its own copy of the tree (a temporary folder; the work tree is never
touched), where mutmut runs the module's tests (MODULES) once to learn which test reaches which
function, then, for each mutant, only the tests that reach the mutated function, fastest first,
stopping at the first failure. The kernels run as Python (``QUADTRACK_KERNELS=pure``: a mutant
is Python code) and the FMUs the tests build go to one temporary build folder.

A mutant is *killed* when a test fails (or it times out: an endless loop), *survives* when every
test passes. The score is ``killed / (mutants - equivalent)``, where the equivalent mutants are
those listed with their reason in tools/mutation_equivalent.yaml (a change that cannot alter any
result, e.g. ``dtype=None`` for ``dtype=float`` on floats); the score without that list is
printed too. ``--report FILE`` writes every count and every survivor as JSON.

Not part of CI's default run: it takes 7 to 50 minutes a module on a loaded 2-core machine
(docs/testing.md, "The last scores").
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
EQUIVALENT = Path(__file__).resolve().with_name("mutation_equivalent.yaml")

#: module -> the tests that check it (in process: a mutant is selected in the test process)
MODULES: dict[str, list[str]] = {
    "fmus/kernels/plant.py": [
        "tests/test_references.py", "tests/test_kinematics.py", "tests/test_quadrotor.py",
        "tests/test_kernels.py::test_the_kernels_copies_of_the_kinematics_agree_to_the_last_bit",
        "tests/test_mutants_plant.py",
    ],
    "fmus/kernels/smc.py": [  # the closed-loop tests of test_controller.py left out: slow
        "tests/test_mutants_smc.py", "tests/test_references.py",
        *(f"tests/test_controller.py::test_{name}" for name in (
            "sat_is_sign_for_zero_boundary_layer", "mixing_inverts_the_plants_eq3_when_feasible",
            "mixing_priorities_attitude_then_thrust_then_yaw",
            "hover_outputs_and_signs_of_the_references")),
    ],
    "fmus/parts/mems.py": ["tests/test_sensors.py", "tests/test_accelerometer.py",
                           "tests/test_mutants_imu.py"],
    "fmus/parts/sensors.py": ["tests/test_sensors.py", "tests/test_accelerometer.py",
                              "tests/test_mutants_imu.py"],
    "estimators/attitude/complementary.py": ["tests/test_attitude.py",
                                             "tests/test_mutants_attitude.py"],
    "estimators/attitude/quaternion.py": ["tests/test_attitude.py",
                                          "tests/test_mutants_attitude.py"],
    "estimators/attitude/gps.py": ["tests/test_attitude.py", "tests/test_mutants_attitude.py"],
    "estimators/tracking/target_motion.py": [
        "tests/test_references.py", "tests/test_target_motion.py", "tests/test_imm.py",
        "tests/test_mutants_tracking.py",
    ],
    "estimators/tracking/imm.py": ["tests/test_imm.py", "tests/test_mutants_tracking.py"],
    "fmus/wind.py": ["tests/test_references.py", "tests/test_wind.py",
                     "tests/test_mutants_wind.py"],
    "estimators/imaging/projection.py": [
        "tests/test_references.py", "tests/test_scene.py", "tests/test_mutants_imaging.py",
    ],
    "estimators/imaging/lens.py": ["tests/test_lens.py", "tests/test_mutants_imaging.py"],
    "orchestrator/engine/node.py": [
        "tests/test_references.py", "tests/test_algorithm.py", "tests/test_mutants_engine.py",
    ],
    "orchestrator/engine/algorithm.py": [
        "tests/test_references.py", "tests/test_algorithm.py", "tests/test_mutants_engine.py",
    ],
    "orchestrator/fmi/archive.py": [
        "tests/test_references.py", "tests/test_mutants_engine.py",
        "tests/test_reliability.py::test_unsafe_archive_entries_are_rejected",
        "tests/test_reliability.py::test_bad_input_gives_one_line_and_status_2",
    ],
}  # fmt: skip

#: mutmut's exit-code classes (mutmut.stats.status_by_exit_code) counted as a kill
KILLED = {"killed", "timeout", "segfault", "caught by type check"}


def existing(tests: list[str]) -> list[str]:
    return [t for t in tests if (ROOT / t.split("::")[0]).is_file()]


def copy_tree(dest: Path) -> None:
    """The files git knows (tracked, and untracked but not ignored) into ``dest``."""
    listed = subprocess.run(
        ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
        cwd=ROOT, capture_output=True, check=True,
    ).stdout.split(b"\0")  # fmt: skip
    for name in filter(None, listed):
        source = ROOT / name.decode()
        if source.is_file():
            target = dest / name.decode()
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, target)


def mutmut_config(module: str, tests: list[str]) -> str:
    package = module.split("/")[0]
    others = [p + "/" for p in ("estimators", "fmus", "orchestrator", "quadtrack") if p != package]
    config = {
        "source_paths": [package + "/"],
        "only_mutate": [module],
        "also_copy": others + ["configs/", "docs/", "results/", "benchmarks/", "tools/"],
        "pytest_add_cli_args_test_selection": tests,
        "pytest_add_cli_args": ["-p", "no:cacheprovider", "--hypothesis-profile=ci",
                                "--no-project-fmus"],
        "timeout_multiplier": 10.0,
        "timeout_constant": 3.0,
    }
    lines = ["", "[tool.mutmut]"]
    lines += [f"{key} = {json.dumps(value)}" for key, value in config.items()]
    return "\n".join(lines) + "\n"


def changed_lines(diff: str) -> tuple[str, str]:
    """The (original, mutated) lines of a mutant's unified diff, stripped."""
    removed = [line[1:].strip() for line in diff.splitlines()
               if line.startswith("-") and not line.startswith("---")]
    added = [line[1:].strip() for line in diff.splitlines()
             if line.startswith("+") and not line.startswith("+++")]  # fmt: skip
    return " / ".join(removed), " / ".join(added)


def equivalents() -> dict[str, list[dict]]:
    return yaml.safe_load(EQUIVALENT.read_text()) or {} if EQUIVALENT.is_file() else {}


def is_listed(module: str, original: str, mutated: str, listed: dict) -> str | None:
    """The reason a (original, mutated) pair is listed as equivalent, or None."""
    for entry in listed.get(module, []):
        if entry["from"].strip() == original and entry["to"].strip() == mutated:
            return entry["why"]
    return None


#: run in the module's copy: the diff of each named mutant (what ``mutmut show`` prints), in
#: one process (a ``mutmut show`` per survivor costs seconds of start-up each)
DIFFS = """
import json, sys
from mutmut.__main__ import find_mutant
from mutmut.mutation.diff_apply import get_diff_for_mutant
names = json.loads(sys.stdin.read())
print(json.dumps({n: get_diff_for_mutant(n, path=find_mutant(n).path) for n in names}))
"""


def survivor_diffs(names: list[str], folder: Path, env: dict) -> dict[str, str]:
    if not names:
        return {}
    done = subprocess.run([sys.executable, "-c", DIFFS], input=json.dumps(names), cwd=folder,
                          env=env, capture_output=True, text=True, check=True)  # fmt: skip
    return json.loads(done.stdout)


def run_module(module: str, work: Path, build: Path, children: int) -> dict:
    tests = existing(MODULES[module])
    folder = work / module.replace("/", "_").removesuffix(".py")
    if folder.exists():
        shutil.rmtree(folder)
    folder.mkdir(parents=True)
    copy_tree(folder)
    with open(folder / "pyproject.toml", "a") as pyproject:
        pyproject.write(mutmut_config(module, tests))
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "MUTANT_UNDER_TEST")}
    env.update(QUADTRACK_KERNELS="pure", QUADTRACK_BUILD_DIR=str(build))
    started = time.monotonic()
    done = subprocess.run(
        ["mutmut", "run", "--max-children", str(children)],
        cwd=folder, env=env, capture_output=True, text=True,
    )  # fmt: skip
    seconds = time.monotonic() - started
    meta = folder / "mutants" / (module + ".meta")
    if not meta.is_file():
        tail = (done.stdout + done.stderr)[-3000:]
        return {"module": module, "error": f"mutmut run failed ({done.returncode}): {tail}"}
    from mutmut.stats import status_by_exit_code

    codes = json.loads(meta.read_text())["exit_code_by_key"]
    untested = sum(code is None for code in codes.values())
    if untested:  # mutmut stopped before them, e.g. a test failing without any mutant
        tail = (done.stdout + done.stderr)[-3000:]
        return {"module": module, "error": f"{untested} of {len(codes)} mutants untested "
                f"(mutmut exit {done.returncode}): {tail}"}
    statuses = {name: status_by_exit_code[code] for name, code in codes.items()}
    listed = equivalents()
    survivors, equivalent = [], []
    names = sorted(n for n, s in statuses.items() if s not in KILLED)
    diffs = survivor_diffs(names, folder, env)
    for name in names:
        diff = diffs[name]
        original, mutated = changed_lines(diff)
        row = {"name": name, "status": statuses[name], "from": original, "to": mutated}
        why = is_listed(module, original, mutated, listed)
        if why is None:
            survivors.append(row | {"diff": diff})
        else:
            equivalent.append(row | {"why": why})
    total = len(statuses)
    killed = sum(s in KILLED for s in statuses.values())
    scored = total - len(equivalent)
    return {
        "module": module,
        "tests": tests,
        "mutants": total,
        "killed": killed,
        "equivalent": equivalent,
        "survived": survivors,
        "score": killed / scored if scored else 1.0,
        "raw_score": killed / total if total else 1.0,
        "seconds": round(seconds, 1),
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("modules", nargs="*", help="default: every module of MODULES")
    parser.add_argument("--list", action="store_true", help="print the modules and their tests")
    parser.add_argument("--children", type=int, default=1, help="mutants tested at once")
    parser.add_argument("--work", default=None, help="folder of the copies (default: a temp one)")
    parser.add_argument("--report", default=None, help="write the results as JSON here")
    parser.add_argument("--show", action="store_true", help="print each survivor's diff")
    args = parser.parse_args(argv)
    if args.list:
        for module, tests in MODULES.items():
            print(f"{module}: {' '.join(existing(tests))}")
        return 0
    unknown = [m for m in args.modules if m not in MODULES]
    if unknown:
        parser.error(f"not in MODULES: {', '.join(unknown)}")
    if shutil.which("mutmut") is None:
        parser.error("mutmut is not installed (pip install -e '.[test]')")
    work = Path(args.work or tempfile.mkdtemp(prefix="quadtrack_mutation_"))
    build = work / "build"
    results = []
    for module in args.modules or list(MODULES):
        print(f"{module}: mutating ...", flush=True)
        result = run_module(module, work, build, args.children)
        results.append(result)
        if "error" in result:
            print(f"{module}: {result['error']}", flush=True)
            continue
        print(
            f"{module}: {result['killed']}/{result['mutants'] - len(result['equivalent'])} "
            f"killed, score {100 * result['score']:.1f} % ({len(result['equivalent'])} "
            f"equivalent listed; without the list {100 * result['raw_score']:.1f} %) "
            f"in {result['seconds']:.0f} s",
            flush=True,
        )
        for row in result["survived"]:
            print(f"    {row['status']}: {row['name']}\n        - {row['from']}\n"
                  f"        + {row['to']}")  # fmt: skip
            if args.show:
                print(re.sub(r"(?m)^", "        ", row["diff"]))
    print("\nmodule                                       mutants  killed  equiv.  score")
    for r in results:
        if "error" in r:
            print(f"{r['module']:44s} error")
            continue
        print(f"{r['module']:44s} {r['mutants']:7d} {r['killed']:7d} {len(r['equivalent']):7d}"
              f" {100 * r['score']:5.1f} %")  # fmt: skip
    if args.report:
        Path(args.report).write_text(json.dumps(results, indent=1) + "\n")
    failed = [r for r in results if "error" in r or r["score"] < 0.9]
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
