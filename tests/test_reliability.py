"""Reliability and security: the bad-input corpus, faults, signals, streaming,
untrusted archives, two instances of one FMU, determinism; hangs in every phase, one run per
output folder, the memory budget, write errors (the promises of docs/security.md).

Subprocesses only where a crash or a signal is the point; the corpus runs in-process (loading
a config or an FMU's description never loads an FMU library)."""

from __future__ import annotations

import contextlib
import io
import json
import os
import shutil
import signal
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
import yaml
from fmpy.util import read_csv

from orchestrator.engine.results import write_csv
from orchestrator.errors import FmuError
from orchestrator.fmi.archive import safe_extract, unpacked
from quadtrack import load, run, simulate
from quadtrack.cli import main
from tests.helpers.events import wait_until

ROOT = Path(__file__).resolve().parent.parent
BAD = Path(__file__).resolve().parent / "data" / "bad"
EXPECTED = yaml.safe_load((BAD / "expected.yaml").read_text())


def cli(*args, timeout=120, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "quadtrack.cli", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=ROOT,
        **kwargs,
    )


def one_error_line(err: str) -> str:
    """The one ``error:`` line of ``err`` (besides warnings and the partial-result note)."""
    assert "Traceback" not in err, err
    notes = ("warning: ", "partial result written to ", "nothing was written to ")
    lines = [line for line in err.splitlines() if not line.startswith(notes)]
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    return lines[0]


# -- bad input ------------------------------------------------------------------------------


COMMANDS = yaml.safe_load((BAD / "commands.yaml").read_text())


def test_the_corpus_is_big_enough():
    files = {p.name for p in BAD.iterdir() if p.suffix.lower() in (".yaml", ".fmu", ".ssp")}
    files -= {"expected.yaml", "commands.yaml"}
    assert files == set(EXPECTED), files ^ set(EXPECTED)
    assert len(files) + len(COMMANDS) >= 128


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_bad_input_gives_one_line_and_status_2(name, tmp_path):
    path = BAD / name
    command = ["info", str(path)] if name.endswith(".fmu") else ["run", str(path)]
    if command[0] == "run":
        command += ["--quiet", "--out", str(tmp_path / "out")]
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        status = main(command)
    line = one_error_line(err.getvalue())
    assert status == 2, err.getvalue()
    assert EXPECTED[name] in line, line
    assert not (tmp_path / "out").exists()  # nothing ran


def _places(case, tmp_path, request) -> dict:
    """The placeholders of a command case: {bad}, {paper}, {configs}, {out}, {tmp} and
    {fmu:Name} (a test FMU of tests/helpers/master_fmus.py)."""
    places = {"{bad}": str(BAD), "{paper}": str(ROOT / "configs" / "paper.yaml"),
              "{configs}": str(ROOT / "configs"), "{out}": str(tmp_path / "out"),
              "{tmp}": str(tmp_path)}  # fmt: skip
    text = json.dumps(case)
    if "{fmu:" in text:
        for name, path in request.getfixturevalue("test_fmus").items():
            places[f"{{fmu:{name}}}"] = str(path)
    return places


def _fill(text: str, places: dict) -> str:
    for key, value in places.items():
        text = text.replace(key, value)
    return text


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_bad_command_lines_give_one_line_and_their_status(name, tmp_path, request):
    """Each case of commands.yaml: ``args`` (after writing its ``files`` into {tmp}) ends
    with ``status`` (default 2) and one line holding ``message``; nothing written to {out}
    unless ``writes`` (a failed run keeps what it recorded: then ``run_json`` holds keys its
    run.json must have, ``rows`` the rows of its result.csv)."""
    case = COMMANDS[name]
    places = _places(case, tmp_path, request)
    for file_name, text in (case.get("files") or {}).items():
        (tmp_path / file_name).write_text(_fill(text, places))
    args = [_fill(str(a), places) for a in case["args"]]
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            status = main(args)
        except SystemExit as exit:  # argparse ends with SystemExit(2)
            status = exit.code
    line = one_error_line(err.getvalue())
    assert status == case.get("status", 2), err.getvalue()
    assert _fill(case["message"], places) in line, line
    out = tmp_path / "out"
    if not case.get("writes"):
        assert not out.exists()  # nothing ran, nothing written
        return
    if "run_json" in case:
        meta = json.loads((out / "run.json").read_text())
        for key, value in case["run_json"].items():
            assert meta[key] == value, (key, meta[key])
    if "rows" in case:
        lines = (out / "result.csv").read_text().splitlines()
        assert lines[0].startswith('"time"') and len(lines) - 1 == case["rows"], lines[:3]


def test_bad_input_through_the_real_command():
    """The installed entry point in a subprocess: status 2, one line, for each kind."""
    for name in ("yaml_recursive.yaml", "fmu_truncated.fmu", "connection_type_mismatch.yaml"):
        command = ["info"] if name.endswith(".fmu") else ["run", "--quiet"]
        done = cli(*command, BAD / name, timeout=60)
        assert done.returncode == 2, done.stderr
        assert EXPECTED[name] in one_error_line(done.stderr)


# -- faults ---------------------------------------------------------------------------------


def faults_config(test_fmus, mode, **experiment):
    return {
        "experiment": {"stop": 0.01, **experiment},
        "components": {
            "src": {"fmu": str(test_fmus["QttIntegrator"]), "start": {"u": 1.0}},
            "bad": {
                "fmu": str(test_fmus["QttFaults"]),
                "parameters": {"mode": mode, "fail_at": 0.004, "hang": 3600.0},
            },
        },
        "record": {"variables": ["src.y", "bad.y"]},
    }


@pytest.mark.parametrize(
    "mode, words, rows",
    [
        (1, ["fmi2DoStep returned fatal", "deliberate failure in do_step", "at t = 0.004 s"], 5),
        (2, ["fmi2DoStep returned discard", "at t = 0.004 s"], 5),
        (3, ["output y is nan", "at t = 0.005 s"], 5),
        (4, ["step did not finish within experiment.step_timeout = 0.5 s", "at t = 0.004 s"], 5),
        (5, ["fmi2EnterInitializationMode returned fatal", "at t = 0 s"], 0),
        (6, ["fmi2ExitInitializationMode returned", "at t = 0 s"], 1),  # the initial row
        (7, ["fmi2Terminate returned", "deliberate failure in terminate", "at t = 0.01 s"], 11),
    ],
    ids=["raise", "discard", "nan", "hang", "raise-enter-init", "raise-exit-init", "terminate"],
)
def test_a_fault_ends_the_run_cleanly_in_a_subprocess(test_fmus, tmp_path, mode, words, rows):
    config = tmp_path / "faults.yaml"
    extra = {"step_timeout": 0.5} if mode == 4 else {}
    config.write_text(yaml.safe_dump(faults_config(test_fmus, mode, **extra)))
    # the hang (mode 4) is an hour: only the watchdog ends it within cli's safety net of 60 s
    done = cli("run", config, "--quiet", "--out", tmp_path / "out", timeout=60)
    assert done.returncode == 1, (done.returncode, done.stderr)  # not a signal: no segfault
    line = one_error_line(done.stderr)
    assert "component bad" in line
    for word in words:
        assert word in line, line
    csv = tmp_path / "out" / "result.csv"
    if not rows:  # failed before the first row: the header only (fmpy cannot read that)
        assert csv.read_text() == '"time","src.y","bad.y"\n'
    result = read_csv(csv) if rows > 1 else csv.read_text().splitlines()[1:]
    assert len(result) == rows
    if rows > 1:
        assert np.allclose(result["src.y"], result["time"])
        assert result["time"][-1] == pytest.approx((rows - 1) * 0.001)
    meta = json.loads((tmp_path / "out" / "run.json").read_text())
    assert meta["status"] == "failed" and "component bad" in meta["message"]
    if mode == 4:  # the hour-long hang was cut short by the watchdog, as run.json says
        assert "experiment.step_timeout = 0.5 s" in meta["message"] and meta["phase"] == "loop"


def test_watchdog_off_and_generous_changes_nothing(test_fmus):
    data = faults_config(test_fmus, 0, step_timeout=5.0)
    assert np.array_equal(run(data), run(faults_config(test_fmus, 0)))


# -- two instances --------------------------------------------------------------------------


def test_two_instances_of_one_fmu_keep_separate_state(fmu, tmp_path):
    path = Path(fmu("GroundTarget"))
    copy = tmp_path / "copy" / "GroundTarget.fmu"
    copy.parent.mkdir()
    shutil.copy(path, copy)  # the same FMU from a second file: extracted once (same content)

    def system(**targets):
        return {
            "experiment": {"stop": 0.5},
            "components": {
                name: {"fmu": fmu_file, "parameters": {"speed": speed, "yt0": 1.0}}
                for name, (fmu_file, speed) in targets.items()
            },
            "record": {"variables": ["*.xt", "*.yt"], "interval": 0.1},
        }

    both = run(system(a=("GroundTarget", 1.0), b=(str(copy), 3.0)))
    alone_a = run(system(a=("GroundTarget", 1.0)))
    alone_b = run(system(b=(str(path), 3.0)))
    assert np.array_equal(both["a.xt"], alone_a["a.xt"])
    assert np.array_equal(both["b.xt"], alone_b["b.xt"])
    assert not np.array_equal(both["a.xt"], both["b.xt"])
    assert unpacked(path)[0] == unpacked(copy)[0]


# -- signals and streaming ------------------------------------------------------------------


def long_run(test_fmus, tmp_path, stop=1000.0):
    config = tmp_path / "long.yaml"
    data = faults_config(test_fmus, 0)
    data["experiment"]["stop"] = stop
    config.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    # the reaper's grace (2 s for a hang in native code, tested below) raised to 60 s: on a
    # loaded machine the main thread may take longer than 2 s to write its outputs, and the
    # reaper would then end the process instead (run.json without ticks_done)
    script = (
        "import functools, sys\n"
        "import orchestrator.engine.execution as execution\n"
        "from quadtrack.cli import main\n"
        "execution.Reaper = functools.partial(execution.Reaper, grace=60.0)\n"
        f"sys.exit(main(['run', {str(config)!r}, '--quiet', '--out', {str(out)!r}]))\n"
    )
    process = subprocess.Popen(
        [sys.executable, "-c", script],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
    )
    return process, out / "result.csv"


def wait_for_rows(process, csv: Path, rows: int) -> None:
    """Until ``csv`` holds more than ``rows`` lines (woken by its writes, not a clock)."""

    def more() -> bool:
        return csv.exists() and csv.read_bytes().count(b"\n") > rows

    wait_until(more, csv.parent, f"{rows} rows in {csv}", process, timeout=SAFETY_NET)


@pytest.mark.parametrize("signum, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_writes_what_was_recorded(test_fmus, tmp_path, signum, status):
    process, csv = long_run(test_fmus, tmp_path)
    wait_for_rows(process, csv, 2000)  # streamed: two simulated seconds are on disk
    process.send_signal(signum)
    _out, err = process.communicate(timeout=60)
    assert process.returncode == status, err
    assert "Traceback" not in err and signal.Signals(signum).name in err
    result = read_csv(csv)
    assert len(result) > 2000 and np.allclose(result["src.y"], result["time"])
    meta = json.loads((csv.parent / "run.json").read_text())
    assert meta["status"] == "interrupted" and meta["signal"] == signal.Signals(signum).name
    # every row up to the stop, nothing lost (the signal may land between a step and its row)
    assert len(result) - 1 <= meta["ticks_done"] <= len(result)


def test_kill_9_loses_at_most_the_last_second(test_fmus, tmp_path):
    process, csv = long_run(test_fmus, tmp_path)
    wait_for_rows(process, csv, 3000)
    process.kill()
    process.communicate(timeout=30)
    result = read_csv(csv)  # whole lines only: each block is one write
    assert len(result) >= 3000 and len(result) % 1000 == 0  # blocks of one simulated second
    assert np.array_equal(result["time"], np.arange(len(result)) * 0.001)
    assert np.allclose(result["src.y"], result["time"])


def test_streamed_file_is_what_the_writer_writes(test_fmus, tmp_path):
    data = {
        "experiment": {"stop": 2.5, "seed": 3},
        "components": {
            "a": {"fmu": str(test_fmus["QttIntegrator"]), "start": {"u": 0.3, "n_in": 2}},
            "g": {"fmu": str(test_fmus["QttGain"]), "parameters": {"k": -1.0 / 3.0}},
        },
        "connections": ["a.y -> g.u", "a.flag_out -> a.flag_in"],
        "record": {"variables": ["g.y", "a.*"], "interval": 0.003},
    }
    result, _info = simulate(load(data), out=tmp_path / "out")
    write_csv(tmp_path / "direct.csv", run(data))
    streamed = (tmp_path / "out" / "result.csv").read_bytes()
    assert streamed == (tmp_path / "direct.csv").read_bytes()
    assert len(read_csv(tmp_path / "out" / "result.csv")) == len(result) == 834


# -- untrusted archives ---------------------------------------------------------------------


def crafted(path: Path, name: str, data: bytes = b"x", link: bool = False) -> Path:
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr("modelDescription.xml", "<fmiModelDescription/>")
        info = zipfile.ZipInfo(name)
        if link:
            info.create_system = 3
            info.external_attr = (0o120777) << 16
        archive.writestr(info, data)
    return path


@pytest.mark.parametrize("suffix", [".fmu", ".ssp"])
@pytest.mark.parametrize(
    "entry, link, words",
    [
        ("../evil.txt", False, "leaves the folder"),
        ("resources/../../evil.txt", False, "leaves the folder"),
        ("/tmp/evil.txt", False, "absolute path"),
        ("C:/evil.txt", False, "absolute path"),
        ("..\\evil.txt", False, "leaves the folder"),
        ("resources/link", True, "symbolic link"),
    ],
)
def test_unsafe_archive_entries_are_rejected(tmp_path, suffix, entry, link, words):
    archive = crafted(tmp_path / f"evil{suffix}", entry, b"/etc/passwd" if link else b"x", link)
    target = tmp_path / "extract"
    with pytest.raises(FmuError, match=words):
        safe_extract(archive, target)
    assert not target.exists() and not (tmp_path / "evil.txt").exists()
    if suffix == ".fmu":
        with pytest.raises(FmuError, match=words):
            unpacked(archive)


def test_the_extraction_folder_is_gone_after_the_process(test_fmus, tmp_path):
    config = tmp_path / "ok.yaml"
    config.write_text(yaml.safe_dump(faults_config(test_fmus, 0)))
    script = (
        "import atexit, sys\n"
        "import orchestrator.fmi.archive as archive\n"
        "from quadtrack.cli import main\n"
        "atexit.register(lambda: print('ROOT', archive._root, flush=True))\n"
        f"sys.argv = ['quadtrack', 'run', {str(config)!r}, '--quiet', '--out', "
        f"{str(tmp_path / 'out')!r}]\n"
        "sys.exit(main())\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=60, cwd=ROOT
    )
    assert done.returncode == 0, done.stderr
    root = Path(done.stdout.split("ROOT", 1)[1].split()[0])
    assert root.name.startswith("cosim_archives_") and not root.exists()


# -- determinism ----------------------------------------------------------------------------


def test_same_config_and_seed_give_identical_files(tmp_path):
    args = ["--stop", "3", "--quiet", "--set", "mission.figures=false"]
    outs = [tmp_path / "one", tmp_path / "two"]
    processes = [
        subprocess.Popen(
            [sys.executable, "-m", "quadtrack.cli", "run", "configs/paper.yaml", "--out", out]
            + args,
            cwd=ROOT,
            stderr=subprocess.PIPE,
            text=True,
        )
        for out in outs
    ]
    for process in processes:
        _out, err = process.communicate(timeout=300)
        assert process.returncode == 0, err
    first, second = ((out / "result.csv").read_bytes() for out in outs)
    assert first == second and first.count(b"\n") == 302  # header + 0 to 3 s every 0.01 s
    # and in this process, a third run
    result = run(ROOT / "configs" / "paper.yaml", set={"mission.figures": False}, stop=3.0)
    write_csv(tmp_path / "here.csv", result)
    assert (tmp_path / "here.csv").read_bytes() == first


# -- hangs in every phase -------------------------------------------------------------------

#: (FMU, parameters, the phase it hangs in); a test waits for the FMU's marker of the hang
HANGS = {
    "py-instantiate": ("QttHangs", {}, "instantiate"),  # QTT_HANG_INSTANTIATE set
    "py-enter-init": ("QttHangs", {"where": 1}, "initialization"),
    "py-terminate": ("QttHangs", {"where": 3, "busy": True}, "terminate"),
    "py-step": ("QttHangs", {"where": 4}, "loop"),
    "c-terminate": ("CHangTerminate", {}, "terminate"),
    "c-step": ("CHangStep", {}, "loop"),
}


#: FMI 3.0 hangs (the pythonfmu3 twin of QttHangs, the C FMI 3.0 FMU): (FMU, parameters,
#: the phase, what the one line says). Every message names the component and the function of
#: the FMU's own version.
HANGS3 = {
    "py3-instantiate": ("QttHangs3", {}, "instantiate", "fmi3InstantiateCoSimulation did not"),
    "py3-enter-init": ("QttHangs3", {"where": 1}, "initialization",
                       "fmi3EnterInitializationMode did not return"),
    "py3-exit-init": ("QttHangs3", {"where": 2}, "initialization",
                      "fmi3ExitInitializationMode did not return"),
    "py3-terminate": ("QttHangs3", {"where": 3, "busy": True}, "terminate",
                      "fmi3Terminate did not return"),
    "py3-step": ("QttHangs3", {"where": 4}, "loop", "step did not finish"),
    "c3-terminate": ("C3HangTerminate", {}, "terminate", "fmi3Terminate did not return"),
    "c3-step": ("C3HangStep", {}, "loop", "a step did not finish"),
}  # fmt: skip


def hang_config(test_fmus, tmp_path, case, **experiment) -> Path:
    name, parameters, *_ = HANGS[case] if case in HANGS else HANGS3[case]
    if name not in test_fmus:
        pytest.skip("no C compiler")
    data = {
        "experiment": {"stop": 0.01, **experiment},
        "components": {
            "src": {"fmu": str(test_fmus["QttIntegrator"]), "start": {"u": 1.0}},
            "bad": {"fmu": str(test_fmus[name]), "parameters": parameters},
        },
        "record": {"variables": ["src.y"]},
    }
    config = tmp_path / "hang.yaml"
    config.write_text(yaml.safe_dump(data))
    return config


def start_hang(config, out, case, **environment) -> subprocess.Popen:
    """The run of ``config`` in a subprocess; its hanging FMU creates ``<out>.hanging`` as the
    hang begins (``QTT_HANG_MARKER``, tests/fmu_sources): :func:`hang_marker`."""
    hang_instantiate = case.endswith("-instantiate")
    env = {**os.environ, **({"QTT_HANG_INSTANTIATE": "1"} if hang_instantiate else {})}
    env["QTT_HANG_MARKER"] = str(hang_marker(out))
    env.update(environment)
    return subprocess.Popen(
        [sys.executable, "-m", "quadtrack.cli", "run", str(config), "--quiet", "--out", out],
        stderr=subprocess.PIPE, text=True, cwd=ROOT, env=env,
    )  # fmt: skip


def hang_marker(out: Path) -> Path:
    return out.parent / f"{out.name}.hanging"


#: the safety net of a test whose FMU hangs (an hour, or for ever in C): nothing but the
#: mechanism under test (the watchdog, a signal) can end the process before it
SAFETY_NET = 120.0


def ended(process) -> str:
    """``process``'s stderr once it has ended; a failure if it still runs after the safety
    net (then what was to end the hang did not)."""
    try:
        _out, err = process.communicate(timeout=SAFETY_NET)
    except subprocess.TimeoutExpired:
        process.kill()
        raise AssertionError(f"the hang was not ended: {process.communicate()}") from None
    return err


@pytest.mark.parametrize("case", sorted(HANGS))
def test_the_watchdog_ends_a_hang_in_any_phase(test_fmus, tmp_path, case):
    config = hang_config(test_fmus, tmp_path, case, step_timeout=0.5)
    out = tmp_path / "out"
    process = start_hang(config, out, case)
    wait_for(hang_marker(out), process)  # the FMU hangs (an hour, or for ever in C)
    err = ended(process)
    assert process.returncode == 1, err
    line = one_error_line(err)
    assert "experiment.step_timeout = 0.5 s" in line or "within 0.5 s" in line, line
    meta = json.loads((out / "run.json").read_text())
    assert meta["status"] == "failed" and meta["phase"] == HANGS[case][2], meta
    assert meta["message"] in line and meta["cleanup"] != "pending"
    if meta["rows"]:
        assert len(read_csv(out / "result.csv")) == meta["rows"]


@pytest.mark.parametrize("case", sorted(HANGS3))
def test_a_hang_of_an_fmi3_fmu_names_its_component_and_fmi3_function(test_fmus, tmp_path, case):
    """The watchdog on FMI 3.0 FMUs (Python and native hangs): the one line and run.json name
    the component and the FMI 3.0 function that hung, never an FMI 2.0 name."""
    config = hang_config(test_fmus, tmp_path, case, step_timeout=0.5)
    out = tmp_path / "out"
    process = start_hang(config, out, case)
    wait_for(hang_marker(out), process)
    err = ended(process)
    assert process.returncode == 1, err
    line = one_error_line(err)
    assert f"component bad: {HANGS3[case][3]}" in line and "fmi2" not in line, line
    meta = json.loads((out / "run.json").read_text())
    assert meta["status"] == "failed" and meta["phase"] == HANGS3[case][2], meta
    assert meta["message"] in line


def test_a_hard_exit_flushes_what_was_written_and_removes_the_extraction_folder(
    test_fmus, tmp_path
):
    """A native hang in a step ends the process from the reaper's thread (no exit handler
    runs): the extraction folder is removed all the same (in the TMPDIR given to the run), the
    rows are in result.csv and the one line and the note reached stderr."""
    config = hang_config(test_fmus, tmp_path, "c3-step", step_timeout=0.5)
    temporary = tmp_path / "tmp"
    temporary.mkdir()
    out = tmp_path / "out"
    process = start_hang(config, out, "c3-step", TMPDIR=str(temporary))
    wait_for(hang_marker(out), process)
    err = ended(process)
    assert process.returncode == 1, err
    assert "hung in native code" in one_error_line(err)
    assert "partial result written to" in err and "(6 rows), run.json" in err
    assert len(read_csv(out / "result.csv")) == 6
    assert list(temporary.iterdir()) == []  # cosim_archives_* was there during the run


#: SIGINT in every phase; SIGTERM takes the same path, two phases are enough
SIGNAL_CASES = [(case, signal.SIGINT, 130) for case in sorted(HANGS)] + [
    (case, signal.SIGTERM, 143) for case in ("c-step", "py-terminate")
]


@pytest.mark.parametrize("case, signum, status", SIGNAL_CASES)
def test_a_signal_ends_a_hang_in_any_phase(test_fmus, tmp_path, case, signum, status):
    config = hang_config(test_fmus, tmp_path, case)  # no step_timeout
    out = tmp_path / "out"
    process = start_hang(config, out, case)
    wait_for(hang_marker(out), process)  # inside the hang (an hour, or for ever in C)
    process.send_signal(signum)
    err = ended(process)
    assert process.returncode == status, err
    assert "Traceback" not in err and signal.Signals(signum).name in err, err
    meta = json.loads((out / "run.json").read_text())
    assert meta["status"] == "interrupted" and meta["signal"] == signal.Signals(signum).name
    assert meta["phase"] == HANGS[case][2], meta


def wait_for(path: Path, process) -> None:
    """Until the file ``path`` exists (woken by its creation, not a clock)."""
    wait_until(path.exists, path.parent, f"the file {path}", process, timeout=SAFETY_NET)


def test_cleanup_is_bounded_without_step_timeout(test_fmus, tmp_path):
    """A native hang in fmi2Terminate, no watchdog: the cleanup timeout (here 1 s instead of
    orchestrator.engine.signals.CLEANUP_TIMEOUT) abandons the instance; every row is kept."""
    config = hang_config(test_fmus, tmp_path, "c-terminate")
    out = tmp_path / "out"
    script = (
        "import sys\n"
        "import orchestrator.engine.signals as signals\n"
        "from quadtrack.cli import main\n"
        "signals.CLEANUP_TIMEOUT = 1.0\n"
        f"sys.argv = ['quadtrack', 'run', {str(config)!r}, '--quiet', '--out', {str(out)!r}]\n"
        "sys.exit(main())\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=30, cwd=ROOT
    )
    assert done.returncode == 1, done.stderr
    line = one_error_line(done.stderr)
    assert "fmi2Terminate did not return within 1 s" in line and "abandoned" in line, line
    assert "partial result written to" in done.stderr and "(11 rows), run.json" in done.stderr
    meta = json.loads((out / "run.json").read_text())
    assert meta["status"] == "failed" and meta["phase"] == "terminate" and meta["rows"] == 11


def test_in_library_use_a_hung_cleanup_is_abandoned(test_fmus, tmp_path, monkeypatch):
    """orchestrator.simulation.simulate returns (raises) with the status; the instance, hung
    in a 30 s sleep in its helper thread, is abandoned: the error says so, which it could not
    if the cleanup had waited for the call (it would have returned, without an error)."""
    import orchestrator.engine.signals as signals
    from orchestrator.errors import SimulationError

    monkeypatch.setattr(signals, "CLEANUP_TIMEOUT", 0.3)
    data = yaml.safe_load(hang_config(test_fmus, tmp_path, "py-terminate").read_text())
    data["components"]["bad"]["parameters"] = {"where": 3, "hang": 30.0}
    with pytest.raises(SimulationError, match="fmi2Terminate did not return") as caught:
        simulate(load(data), out=tmp_path / "out")
    assert "within 0.3 s of wall time (the cleanup timeout): instance abandoned" in str(
        caught.value
    )
    assert caught.value.info["phase"] == "terminate" and len(caught.value.result) == 11
    assert json.loads((tmp_path / "out" / "run.json").read_text())["status"] == "failed"


# -- one run per output folder --------------------------------------------------------------


def test_a_second_run_on_the_same_folder_is_refused(test_fmus, tmp_path):
    from orchestrator.simulation import folder_lock

    config = tmp_path / "ok.yaml"
    config.write_text(yaml.safe_dump(faults_config(test_fmus, 0)))
    out = tmp_path / "out"
    with folder_lock(out):  # another run holds it (flock: per open file, also in-process)
        before = sorted(p.name for p in out.iterdir())
        done = cli("run", config, "--quiet", "--out", out, timeout=60)
        assert done.returncode == 2, done.stderr
        line = one_error_line(done.stderr)
        assert line == f"error: {out}: another run is writing to this folder (pid {os.getpid()})"
        assert sorted(p.name for p in out.iterdir()) == before  # nothing written
    done = cli("run", config, "--quiet", "--out", out, timeout=60)  # released: runs
    assert done.returncode == 0, done.stderr
    assert len(read_csv(out / "result.csv")) == 11


# -- memory budget --------------------------------------------------------------------------


def test_a_result_over_the_memory_budget_is_refused_up_front(test_fmus, tmp_path):
    """Held in memory (no output folder): refused before any FMU is opened. Streamed to a
    folder (the command line's runs): streaming-only, nothing held in memory, not refused."""
    from orchestrator.engine.recorder import holds_result
    from orchestrator.errors import ConfigError

    data = faults_config(test_fmus, 0, step=1.0e-9)
    data["experiment"]["stop"] = 10.0  # 1e10 rows of 3 columns: 224 GiB
    with pytest.raises(ConfigError, match="memory budget of 2 GiB: raise record.interval"):
        run(data)
    system = load(data)
    assert not holds_result(system)  # a streamed run of it keeps no rows in memory
    data["experiment"]["stop"] = 1.0e-6  # 1e3 rows: held
    assert holds_result(load(data))


def test_a_streamed_block_is_bounded_by_bytes(tmp_path):
    from types import SimpleNamespace

    from orchestrator.engine.recorder import BLOCK_BYTES, ResultRows

    columns = [SimpleNamespace(full=f"c.v{i}", type="Real") for i in range(1000)]
    recorder = ResultRows(columns, [], 10**9, 1, 0.0, 1e-9, stream=tmp_path / "r.csv")
    assert recorder.capacity == BLOCK_BYTES // (25 * 1001)
    assert recorder.data.nbytes <= BLOCK_BYTES
    recorder.close()


# -- write errors ---------------------------------------------------------------------------


def test_a_full_disk_gives_one_line_and_whole_lines(test_fmus, tmp_path, monkeypatch):
    """os.write: the third block is half written, then ENOSPC: cut back to two blocks."""
    import orchestrator.engine.recorder as recorder

    real_write = os.write
    calls = {"n": 0}

    def full_disk(fd, data):
        if len(data) > 10_000:  # the blocks of result.csv (not the header)
            calls["n"] += 1
            if calls["n"] == 3:
                return real_write(fd, bytes(data[: len(data) // 2]))
            if calls["n"] > 3:
                raise OSError(28, "No space left on device")
        return real_write(fd, data)

    config = tmp_path / "long.yaml"
    data = faults_config(test_fmus, 0)
    data["experiment"]["stop"] = 5.0
    config.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    monkeypatch.setattr(recorder.os, "write", full_disk)
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        status = main(["run", str(config), "--quiet", "--out", str(out)])
    monkeypatch.undo()
    assert status == 1
    line = one_error_line(err.getvalue())
    assert line.startswith(f"error: {out / 'result.csv'}: cannot write: No space left on device")
    assert "result.csv (2000 rows), run.json" in err.getvalue()
    result = read_csv(out / "result.csv")  # whole lines only
    assert len(result) == 2000 and np.allclose(result["src.y"], result["time"])
    meta = json.loads((out / "run.json").read_text())
    assert meta["status"] == "failed" and "No space left on device" in meta["message"]


def test_an_unwritable_folder_says_nothing_was_written(test_fmus, tmp_path):
    config = tmp_path / "ok.yaml"
    config.write_text(yaml.safe_dump(faults_config(test_fmus, 0)))
    (tmp_path / "file").write_text("not a folder")
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        status = main(["run", str(config), "--quiet", "--out", str(tmp_path / "file" / "out")])
    assert status == 2  # an output folder that cannot be made is bad input
    line = one_error_line(err.getvalue())
    assert "cannot create the output folder: Not a directory" in line, line
    assert "partial result" not in err.getvalue()


def test_the_header_quoting_stays_readable(test_fmus, tmp_path):
    from orchestrator.engine.results import header

    path = tmp_path / "h.csv"
    path.write_text(header(["time", "a.x[1]", "b.der(y)"]) + "0,1,2\n")
    assert read_csv(path).dtype.names == ("time", "a.x[1]", "b.der(y)")


@pytest.mark.parametrize("signum, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_during_the_mission_figures_is_not_lost(tmp_path, monkeypatch, capsys,
                                                         signum, status):  # fmt: skip
    """A stop signal while the mission's figures are drawn (after the run) ends the command
    with its status, says so in one line and in run.json (phase outputs); the rows stay."""
    import quadtrack.mission.figures as figures

    drawn = []

    def figures_then_a_signal(result, out, spec):
        drawn.append(len(result))
        os.kill(os.getpid(), signum)  # delivered here, in the main thread: as from a user

    monkeypatch.setattr(figures, "mission_figures", figures_then_a_signal)
    out = tmp_path / "out"
    paper = ROOT / "configs" / "paper.yaml"
    assert main(["run", str(paper), "--stop", "1", "--quiet", "--out", str(out)]) == status
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert err.startswith(f"interrupted by {signal.Signals(signum).name}; partial result written "
                          f"to {out}: result.csv"), err  # fmt: skip
    meta = json.loads((out / "run.json").read_text())
    assert (meta["status"], meta["phase"]) == ("interrupted", "outputs"), meta
    assert meta["signal"] == signal.Signals(signum).name
    assert drawn == [len(read_csv(out / "result.csv"))]


@pytest.mark.slow
def test_sigint_to_a_dask_sweep_is_said_and_keeps_the_stored_runs(tmp_path):
    """Ctrl-C while a Dask cluster runs a campaign: exit 130, the line says the signal, the
    runs finished before it stay in runs.jsonl (a resumed sweep keeps them)."""
    campaign = tmp_path / "c.yml"
    campaign.write_text(f"base: {ROOT / 'configs' / 'paper.yaml'}\nruns: 6\n"
                        "set:\n  experiment.stop: 0.5\n")  # fmt: skip
    out = tmp_path / "out"
    process = subprocess.Popen(
        [sys.executable, "-m", "quadtrack.cli", "sweep", str(campaign), "--workers", "1",
         "--out", str(out)], stderr=subprocess.PIPE, text=True, cwd=ROOT,
    )  # fmt: skip
    store = out / "runs.jsonl"
    # one run stored (the safety net: the cluster's start and a run, on a loaded machine)
    wait_until(lambda: store.exists() and store.read_bytes().count(b"\n") > 0, out,
               "a stored run", process, timeout=10 * SAFETY_NET)  # fmt: skip
    process.send_signal(signal.SIGINT)
    _out, err = process.communicate(timeout=10 * SAFETY_NET)
    assert process.returncode == 130, err
    assert "Traceback" not in err and err.strip().splitlines()[-1].endswith("interrupted by SIGINT")
    assert 1 <= len((out / "runs.jsonl").read_text().splitlines()) < 6
