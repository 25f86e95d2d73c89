"""The command line itself, through ``quadtrack.cli.main`` and a real process: ``--version``,
the log options before or after the sub-command, and every command's ``--help`` (defaults
and an example each)."""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from quadtrack.cli import main, make_parser
from tests.helpers.master_fmus import write_chain_config

ROOT = Path(__file__).resolve().parents[1]


def subparsers() -> dict[str, argparse.ArgumentParser]:
    actions = [a for a in make_parser()._actions if isinstance(a, argparse._SubParsersAction)]
    return dict(actions[0].choices)


def quadtrack(*arguments: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-m", "quadtrack.cli", *arguments], cwd=ROOT,
                          env=env, capture_output=True, text=True, timeout=300)  # fmt: skip


def test_version_is_one_line_with_the_package_version():
    from importlib import metadata

    done = quadtrack("--version")
    assert done.returncode == 0 and done.stderr == ""
    (line,) = done.stdout.splitlines()
    assert line.startswith(f"quadtrack {metadata.version('quadtrack')} (Python ")
    assert f"fmpy {metadata.version('fmpy')}" in line


@pytest.mark.parametrize("where", ["before", "after"])
def test_log_options_are_taken_before_or_after_the_subcommand(where):
    options = ["--debug", "-v", "-q"]
    argv = [*options, "info", "Quadrotor"] if where == "before" else ["info", "Quadrotor",
                                                                      *options]  # fmt: skip
    args = make_parser().parse_args(argv)
    assert (args.debug, args.verbose, args.quiet) == (True, 1, True)
    plain = make_parser().parse_args(["info", "Quadrotor"])
    assert (plain.debug, plain.verbose, plain.quiet) == (False, 0, False)
    # given before, not reset by the sub-command's own defaults
    assert make_parser().parse_args(["--debug", "-vv", "info", "X"]).verbose == 2


def test_debug_after_the_subcommand_prints_the_traceback(monkeypatch, capsys):
    """An unexpected error: one line, and the traceback too with --debug after the command."""
    import quadtrack.commands.fmus as group

    def broken(args):
        raise RuntimeError("an unexpected failure")

    monkeypatch.setattr(group, "cmd_info", broken)
    assert main(["info", "Quadrotor"]) == 1
    plain = capsys.readouterr().err
    assert plain.splitlines() == ["error: RuntimeError: an unexpected failure (quadtrack "
                                  "--debug ... prints the traceback)"]  # fmt: skip
    assert main(["info", "Quadrotor", "--debug"]) == 1
    debug = capsys.readouterr().err
    assert "Traceback (most recent call last)" in debug and "in broken" in debug


def test_verbose_says_what_was_loaded_and_quiet_says_nothing(test_fmus, tmp_path):
    config = write_chain_config(tmp_path / "plain.yaml", test_fmus)
    out = tmp_path / "out"
    verbose = quadtrack("run", str(config), "--out", str(out), "-vv")
    assert verbose.returncode == 0, verbose.stderr
    lines = verbose.stderr.splitlines()
    assert lines[0].startswith(f"loaded {config}: 2 components, ")
    assert any(line.startswith("  src: ") and str(test_fmus["QttIntegrator"]) in line
               for line in lines)  # fmt: skip
    assert f"to {out}/result.csv" in verbose.stderr and "  gain.y [Real]" in lines
    quiet = quadtrack("-q", "run", str(config), "--out", str(out))
    assert quiet.returncode == 0 and quiet.stderr == "" and quiet.stdout == ""


@pytest.mark.parametrize("command", sorted(subparsers()))
def test_every_command_has_an_example_and_shows_its_defaults(command, capsys):
    with pytest.raises(SystemExit) as ended:
        main([command, "--help"])
    assert ended.value.code == 0
    text = capsys.readouterr().out
    flat = " ".join(text.split())
    examples = text.split("examples:\n", 1)[1].splitlines()
    assert examples and all(line.startswith(f"  quadtrack {command} ") or
                            line.startswith("  quadtrack ") for line in examples)  # fmt: skip
    assert any(f"quadtrack {command}" in line for line in examples)
    parser = subparsers()[command]
    for action in parser._actions:
        shown = action.default not in (None, False, [], argparse.SUPPRESS)
        if action.option_strings and action.nargs != 0 and shown:
            assert "default" in (action.help or "") or f"(default: {action.default})" in flat


def test_sweep_takes_set_and_stop_as_run_does(tmp_path, capsys):
    """--stop and --set reach every run of the campaign (over the spec's own set:), and
    are refused in one line as run refuses them."""
    import json

    import yaml

    spec = tmp_path / "campaign.yaml"
    spec.write_text(yaml.safe_dump({
        "base": str(ROOT / "configs" / "paper.yaml"), "runs": 2, "seed": 3, "seeds": "base",
        "set": {"experiment.stop": 1.0, "mission.figures": False},
        "vary": {"uav.m": {"dist": "uniform", "relative": 0.1}},
    }))  # fmt: skip
    out = tmp_path / "sweep"
    argv = ["sweep", str(spec), "--workers", "0", "--in-process", "--out", str(out), "-q",
            "--stop", "0.03", "--set", "target.speed=0.25", "--set", "uav.Jr=7e-5"]
    assert main(argv) == 0
    assert capsys.readouterr().out.splitlines()[-1].startswith("2 runs (ok 2")
    records = [json.loads(line) for line in (out / "runs.jsonl").read_text().splitlines()]
    for record in records:
        assert "experiment.stop=0.03" in record["set"] and "target.speed=0.25" in record["set"]
        assert "uav.Jr=7e-05" in record["set"] or "uav.Jr=7.0e-05" in record["set"]
    campaign = json.loads((out / "campaign.json").read_text())
    assert campaign["set"]["experiment.stop"] == 0.03 and campaign["set"]["uav.Jr"] == 7e-5
    saved = tmp_path / "one"
    assert main(["sweep", str(spec), "--workers", "0", "--in-process", "--out", str(saved),
                 "--stop", "0.03", "--runs", "1", "--save-runs", "-q"]) == 0  # fmt: skip
    (run_json,) = saved.glob("runs/*/run.json")
    assert json.loads(run_json.read_text())["experiment"]["stop"] == 0.03
    capsys.readouterr()
    assert main(["sweep", str(spec), "--set", "nodot=1", "--out", str(out)]) == 2
    assert capsys.readouterr().err.splitlines() == ["error: --set nodot=1: expected "
                                                    "comp.var=value"]  # fmt: skip
    assert main(["sweep", str(spec), "--set", "nobody.m=1", "--out", str(out)]) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert line == "error: --set: nobody.m: unknown component 'nobody'"


def test_compare_takes_the_committed_references_metrics(short_mission, tmp_path, capsys):
    """results/ holds metrics.json and no result.csv: compare prints its metrics as written
    beside a run's computed ones, and overlays only the runs that have a result."""
    import json
    import math
    import shutil

    from quadtrack.mission.metrics import mission_metrics
    from quadtrack.mission.outputs import load_run

    reference = ROOT / "results" / "paper_pid"
    assert not (reference / "result.csv").exists()
    out = tmp_path / "cmp"
    assert main(["compare", str(short_mission), str(reference), "--out", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split() == ["metric", short_mission.name, "paper_pid"]
    assert lines[-1].startswith("figure: none (fewer than two of the runs have a result.csv")
    table = {line.split()[0]: line.split()[1:] for line in lines[1:-1]}
    written = json.loads((reference / "metrics.json").read_text())
    computed = mission_metrics(*load_run(short_mission))
    for name, (ours, theirs) in table.items():
        if name in written:
            assert float(theirs) == pytest.approx(written[name], rel=1e-4), name
        else:  # a metric newer than the reference: not there, shown as nan
            assert math.isnan(float(theirs)), name
        if computed[name] is None or math.isnan(computed[name]):
            assert math.isnan(float(ours)), name
        else:
            assert float(ours) == pytest.approx(computed[name], rel=1e-4, abs=1e-12), name
    assert not (out / "compare.png").exists()
    # two runs with a result and the reference: the figure overlays the two, names repeated
    again = tmp_path / "again" / short_mission.name
    again.mkdir(parents=True)
    for name in ("result.csv", "run.json"):
        shutil.copy(short_mission / name, again / name)
    assert main(["compare", str(short_mission), str(again), str(reference), "--out",
                 str(out)]) == 0  # fmt: skip
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split()[1:] == [f"{short_mission.parent.name}/{short_mission.name}",
                                    f"again/{short_mission.name}", "results/paper_pid"]  # fmt: skip
    assert lines[-1] == f"figure: {out / 'compare.png'}" and (out / "compare.png").is_file()
    # a folder with neither file: one line, bad input
    assert main(["compare", str(short_mission), str(tmp_path)]) == 2
    assert capsys.readouterr().err.splitlines() == [
        f"error: {tmp_path}: no result.csv (expected a folder written by quadtrack run)"
    ]


def test_run_writes_mat_and_parquet_beside_csv_with_the_recorded_variables(test_fmus, tmp_path):
    """--record chooses the columns, --format adds result.mat and result.parquet holding
    result.csv's values to the bit."""
    import pyarrow.parquet as pq
    from fmpy.util import read_csv
    from scipy.io import loadmat

    config = write_chain_config(tmp_path / "plain.yaml", test_fmus)
    out = tmp_path / "out"
    done = quadtrack("run", str(config), "--out", str(out), "--record", "gain.*",
                     "--format", "mat", "--format", "parquet")  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert f"{out}/result.mat: written" in done.stderr.splitlines()
    assert f"{out}/result.parquet: written" in done.stderr.splitlines()
    result = read_csv(str(out / "result.csv"))
    names = result.dtype.names
    assert names[0] == "time" and names[1:] and all(n.startswith("gain.") for n in names[1:])
    mat = loadmat(str(out / "result.mat"), simplify_cells=True)
    assert list(mat["names"]) == list(names)
    assert np.array_equal(mat["time"], result["time"])
    assert np.array_equal(mat["data"], np.column_stack([result[n] for n in names]))
    assert np.array_equal(mat["gain"]["y"], result["gain.y"])
    table = pq.read_table(out / "result.parquet")
    assert table.column_names == list(names)
    for name in names:
        assert np.array_equal(table[name].to_numpy(), result[name]), name


def test_record_keeps_a_missions_columns(tmp_path):
    from fmpy.util import read_csv

    from quadtrack.mission.outputs import SECTION
    from quadtrack.project import load

    out = tmp_path / "out"
    done = quadtrack("run", "configs/paper.yaml", "--stop", "0.05", "--record", "uav.w1_actual",
                     "--out", str(out), "-q")  # fmt: skip
    assert done.returncode == 0, done.stderr
    names = set(read_csv(str(out / "result.csv")).dtype.names)
    spec = load("configs/paper.yaml").sections["mission"]
    assert names == {"time", "uav.w1_actual", *SECTION.columns(spec)}
    assert (out / "metrics.json").is_file()


def test_a_missing_format_package_is_one_line_naming_the_extra(test_fmus, tmp_path, monkeypatch,
                                                               capsys):  # fmt: skip
    config = write_chain_config(tmp_path / "plain.yaml", test_fmus)
    monkeypatch.setitem(sys.modules, "pyarrow.parquet", None)  # import fails as if absent
    assert main(["run", str(config), "--out", str(tmp_path / "o"), "--format", "parquet"]) == 2
    assert capsys.readouterr().err.splitlines() == [
        "error: --format parquet needs pyarrow, which is not installed: pip install "
        "'quadtrack[formats]' (or pip install pyarrow)"
    ]
    assert not (tmp_path / "o").exists()  # said before anything ran
    with pytest.raises(SystemExit) as ended:  # argparse's own refusal, in one line
        main(["run", str(config), "--format", "xlsx"])
    assert ended.value.code == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith("error: quadtrack run: argument --format: invalid choice: 'xlsx'")


def test_an_fmi3_fmu_with_array_variables_is_refused_at_load_in_one_line(test_fmus, tmp_path):
    """C3Types with its input u made a 3-vector (<Dimension start="3"/>): run and info say
    so in one line, exit 2, before anything is instantiated."""
    import zipfile

    if "C3Types" not in test_fmus:
        pytest.skip("no C compiler: the C test FMUs are not built")
    arrays = tmp_path / "Arrays.fmu"
    with zipfile.ZipFile(test_fmus["C3Types"]) as source, zipfile.ZipFile(arrays, "w") as out:
        for item in source.infolist():
            data = source.read(item.filename)
            if item.filename == "modelDescription.xml":
                old = b'<Float64 name="u" valueReference="1" causality="input" start="0"/>'
                assert old in data
                data = data.replace(old, old[:-2] + b'><Dimension start="3"/></Float64>')
            out.writestr(item, data)
    config = tmp_path / "arrays.yaml"
    config.write_text(f"experiment: {{stop: 0.01}}\ncomponents:\n  a: {{fmu: {arrays}}}\n")
    expected = (f"{arrays}: array variables u (FMI 3.0 <Dimension>): the master runs FMUs "
                "of scalar variables only")  # fmt: skip
    done = quadtrack("run", str(config), "--out", str(tmp_path / "out"))
    assert done.returncode == 2
    assert done.stderr.splitlines() == [f"error: {config}: components.a.fmu: {expected}"]
    assert not (tmp_path / "out" / "result.csv").exists()
    done = quadtrack("info", str(arrays))
    assert done.returncode == 2 and done.stderr.splitlines() == [f"error: {expected}"]
