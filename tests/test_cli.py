"""The command line itself, through ``quadtrack.cli.main`` and a real process: ``--version``,
the log options before or after the sub-command, and every command's ``--help`` (defaults
and an example each)."""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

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
