"""Shared fixtures and the suite's rules (docs/testing.md).

- Outputs of tests go to temporary folders: the project's FMUs (built on demand, content-hash
  cached) and the compiled kernels go to ``$QUADTRACK_BUILD_DIR`` when it is set (a cache a
  developer keeps between sessions), otherwise to a folder made for this session; never to the
  tree's ``build/``. The variable is set here before anything of the project is imported, so
  every subprocess a test starts builds into the same folder.
- Hypothesis profiles: ``dev`` (the default: new examples each run) and ``ci`` (derandomized:
  the same examples every run; ``.ci/run`` passes ``--hypothesis-profile=ci``). Neither has a
  deadline: a wall-clock bound per example would make a loaded machine fail a correct test.
- ``--strict-skips`` (``.ci/run``): any skipped or xfailed test whose reason is not in
  ``tests/allowed_skips.yaml`` fails the session, with the list of them.
- ``--no-project-fmus`` (tools/mutation.py): only the tests that need none of the project's
  FMUs (no ``fmu`` or ``fmu3`` fixture).
"""

import os
import re
import tempfile
from pathlib import Path

if not os.environ.get("QUADTRACK_BUILD_DIR"):
    os.environ["QUADTRACK_BUILD_DIR"] = tempfile.mkdtemp(prefix="quadtrack_test_build_")

import pytest  # noqa: E402
import yaml  # noqa: E402
from hypothesis import settings  # noqa: E402

from fmus.fmi.build import fmu_path  # noqa: E402
from tests.helpers.master_fmus import build_test_fmus  # noqa: E402
from tests.helpers.workers import once_for_all_workers  # noqa: E402

ALLOWED_SKIPS = Path(__file__).resolve().parent / "allowed_skips.yaml"

settings.register_profile("dev", deadline=None, print_blob=True)
settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True, database=None)
settings.load_profile("dev")  # --hypothesis-profile=ci (hypothesis's own option) overrides it


def pytest_addoption(parser):
    parser.addoption(
        "--strict-skips",
        action="store_true",
        help="fail the session on a skip or xfail whose reason is not in tests/allowed_skips.yaml",
    )
    parser.addoption(
        "--no-project-fmus",
        action="store_true",
        help="deselect the tests that build the project's FMUs (the fmu and fmu3 fixtures): "
        "tools/mutation.py runs the in-process tests of a module on each mutant",
    )


def pytest_collection_modifyitems(config, items):
    if not config.getoption("--no-project-fmus"):
        return
    builds = {"fmu", "fmu3"}
    kept = [item for item in items if not builds & set(getattr(item, "fixturenames", ()))]
    if len(kept) < len(items):
        config.hook.pytest_deselected(items=[i for i in items if i not in kept])
        items[:] = kept


def allowed_skips() -> dict[str, str]:
    """``{reason pattern: why it may skip}`` from tests/allowed_skips.yaml."""
    return yaml.safe_load(ALLOWED_SKIPS.read_text()) or {}


def skip_reason(report) -> str:
    if hasattr(report, "wasxfail"):
        return f"xfail: {report.wasxfail}"
    longrepr = report.longrepr
    reason = longrepr[2] if isinstance(longrepr, tuple) else str(longrepr)
    return reason.removeprefix("Skipped: ")


_skipped: list[tuple[str, str]] = []


def pytest_runtest_logreport(report):
    if report.skipped or (hasattr(report, "wasxfail") and report.when == "call"):
        _skipped.append((report.nodeid, skip_reason(report)))


def unexpected_skips(skipped, patterns) -> list[tuple[str, str]]:
    """The ``(test, reason)`` of ``skipped`` that match none of ``patterns`` (re.search)."""
    return [(test, why) for test, why in skipped if not any(re.search(p, why) for p in patterns)]


def pytest_sessionfinish(session, exitstatus):
    if not session.config.getoption("--strict-skips"):
        return
    unexpected = unexpected_skips(_skipped, allowed_skips())
    if unexpected:
        reporter = session.config.pluginmanager.get_plugin("terminalreporter")
        lines = [f"{len(unexpected)} skip(s) not in {ALLOWED_SKIPS.name} (--strict-skips):"]
        lines += [f"  {test}: {why}" for test, why in unexpected]
        if reporter is not None:
            reporter.write_line("\n".join(lines), red=True)
        else:
            print("\n".join(lines))
        session.exitstatus = pytest.ExitCode.TESTS_FAILED


#: tests/test_mission.py's short mission: tracking forced at 14 s, during the climb, on a
#: target walking east at 0.8 m/s that is at (8.5, 7.5) then (paper.yaml otherwise)
SHORT_MISSION = {
    "guidance.track_start_time": 14.0,
    "target.motion": 1,
    "target.xt0": -2.7,
    "target.yt0": 7.5,
    "target.psit0": 0.0,
    "target.speed": 0.8,
}


@pytest.fixture(scope="session")
def short_mission(tmp_path_factory):
    """The folder ``quadtrack run configs/paper.yaml --stop 24`` wrote for the short mission
    (result.csv, run.json, metrics.json and the figures): run once, read by tests/test_mission.py
    and tests/test_commands.py."""
    from quadtrack.cli import main

    def make() -> str:
        out = tmp_path_factory.mktemp("short_mission") / "short"
        sets = [a for key, value in SHORT_MISSION.items() for a in ("--set", f"{key}={value}")]
        root = Path(__file__).resolve().parents[1]
        args = ["run", str(root / "configs" / "paper.yaml"), "--stop", "24", "--quiet"]
        assert main([*args, "--out", str(out), *sets]) == 0
        return str(out)

    return Path(once_for_all_workers(tmp_path_factory, "short_mission", make))


@pytest.fixture(scope="session")
def fmu():
    """``fmu("Quadrotor")`` -> path of the up-to-date built FMU."""
    return fmu_path


@pytest.fixture(scope="session")
def test_fmus(tmp_path_factory):
    """The master's test FMUs by name: QttIntegrator, QttGain, QttFaulty, QttFaults, CGain,
    CEnum (tests/helpers/master_fmus.py)."""

    def make() -> dict[str, str]:
        return {name: str(path) for name, path in build_test_fmus().items()}

    built = once_for_all_workers(tmp_path_factory, "test_fmus", make)
    return {name: Path(path) for name, path in built.items()}
