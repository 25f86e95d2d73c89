"""Processes that ran our FMUs with the Kalman option (scipy in the FMU) exit cleanly.

pythonfmu 0.7.0's library resets its interpreter holder in a library destructor that runs
after the holder's own static destructor at process exit: a write into freed heap memory,
which later aborts the process ("corrupted double-linked list") or crashes a non-Python
host's Py_Finalize. The FMI adapter registers the library's ``finalizePythonInterpreter``
to run first (``fmus.fmi.exit_guard.guard_library_exit``, docs/fmus.md). These tests end every
process normally: no ``os._exit``.
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from quadtrack import simulate_single

ROOT = Path(__file__).resolve().parent.parent
HEAP_ERRORS = ("corrupted", "double free", "malloc():", "free():")


def _bench_exit():
    """``benchmarks/bench_exit.py`` as a module: its host scripts are the ones tested here."""
    spec = importlib.util.spec_from_file_location("bench_exit", ROOT / "benchmarks/bench_exit.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# A user's own script: fmpy, the VisionEstimator alone with the Kalman option and a moving
# target (the filter updates every frame), and a normal end of the process.
USER_SCRIPT = _bench_exit().FMPY_SCRIPT + 'print("scipy" in sys.modules)\n'


def _run_user_script(fmu_file: Path, tmp_path: Path, env=None) -> subprocess.CompletedProcess:
    script = tmp_path / "user_script.py"
    script.write_text(USER_SCRIPT)
    return subprocess.run(
        [sys.executable, str(script), str(fmu_file), "1.0"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=os.environ | (env or {}),
        timeout=120,
    )


def _assert_clean(done: subprocess.CompletedProcess) -> None:
    assert done.returncode == 0, done.stderr[-2000:]
    assert not any(text in done.stderr for text in HEAP_ERRORS), done.stderr[-2000:]


def _bundled_adapters(model: str):
    """The FMI adapter modules bundled in the loaded FMUs of ``model`` (one per source hash)."""
    prefix = f"qt_{model.lower()}_"
    return [
        module
        for name, module in sys.modules.items()
        if name.startswith(prefix) and name.endswith(".fmus.fmi.exit_guard")
    ]


def test_kalman_fmu_registers_the_exit_guard(fmu):
    simulate_single(fmu("VisionEstimator"), 0.1, 1.0 / 120.0, start_values={"flow_method": 1})
    adapters = _bundled_adapters("VisionEstimator")
    assert adapters
    guarded = [path for module in adapters for path in module._exit_guarded]
    assert guarded and all(path.endswith("VisionEstimator.so") for path in guarded)
    assert all(module._exit_guard_registrations >= 1 for module in adapters)


def test_user_script_with_kalman_option_exits_cleanly(fmu, tmp_path):
    for _ in range(5):
        done = _run_user_script(fmu("VisionEstimator"), tmp_path)
        _assert_clean(done)
        assert done.stdout.strip().splitlines()[-1] == "True"  # scipy was loaded by the FMU


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("valgrind") is None, reason="needs valgrind")
def test_no_use_after_free_at_exit_under_valgrind(fmu, tmp_path):
    """The regression test that does not depend on heap luck: without the guard, memcheck
    reports "Invalid read of size 4 at finalizePythonInterpreter ... inside a block of size
    128 free'd" in every process that kept a pythonfmu library loaded until exit."""
    log = tmp_path / "memcheck.txt"
    script = tmp_path / "user_script.py"
    script.write_text(USER_SCRIPT)
    done = subprocess.run(
        [
            "valgrind",
            f"--log-file={log}",
            sys.executable,
            str(script),
            str(fmu("VisionEstimator")),
            "0.5",
        ],
        capture_output=True,
        text=True,
        env=os.environ | {"PYTHONMALLOC": "malloc"},
        timeout=900,
    )
    _assert_clean(done)
    report = log.read_text()
    assert "ERROR SUMMARY" in report
    assert "finalizePythonInterpreter" not in report


@pytest.mark.slow
def test_mission_in_process_cli_exits_cleanly(tmp_path):
    """The six FMUs of configs/paper.yaml (Kalman option) through ``quadtrack.cli.main``
    with argv (which returns, no ``os._exit``), with the tcache off. Without the guard these
    seeds aborted ("corrupted double-linked list") in some sessions, not in all: the heap
    layout at exit varies; the valgrind test above is the deterministic one."""
    script = tmp_path / "cli_host.py"
    script.write_text(
        "import sys\nfrom quadtrack.cli import main\n"
        "sys.exit(main(['run', sys.argv[1], '--stop', '2', '--quiet', '--out', sys.argv[2]]))\n"
    )
    for seed in (11, 17, 18, 11, 17, 18):
        done = subprocess.run(
            [sys.executable, str(script), str(ROOT / "configs/paper.yaml"), str(tmp_path / "run")],
            capture_output=True,
            text=True,
            cwd=tmp_path,
            env=os.environ
            | {"PYTHONHASHSEED": str(seed), "GLIBC_TUNABLES": "glibc.malloc.tcache_count=0"},
            timeout=300,
        )
        _assert_clean(done)
