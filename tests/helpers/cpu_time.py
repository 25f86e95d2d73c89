"""What each test costs in CPU time, a measure the machine's load barely changes (wall time
on a shared machine stretches with the load): a pytest plugin, loaded by name.

    python -m pytest -p tests.helpers.cpu_time --cpu-times=30 --cpu-times-json=cpu.json

Per test (setup, call and teardown): the user + system time of this process and of the
children it has reaped (subprocesses, the FMUs' and Dask's processes once ended), from
``getrusage``. The session's total and the ``--cpu-times`` most expensive tests are printed at
the end; ``--cpu-times-json`` writes ``{test id: seconds}``. Under pytest-xdist each worker
measures its own tests (the JSON is the controller's: empty), so measure at ``-n 0``.
"""

from __future__ import annotations

import json
import resource
from collections import Counter

import pytest

_spent: Counter = Counter()


def pytest_addoption(parser):
    group = parser.getgroup("cpu_time")
    group.addoption("--cpu-times", type=int, default=20, metavar="N",
                    help="print the N tests that cost the most CPU time")  # fmt: skip
    group.addoption("--cpu-times-json", default=None, metavar="FILE",
                    help="write {test id: CPU seconds} to FILE")  # fmt: skip


def cpu_seconds() -> float:
    """User + system seconds of this process and of its reaped children."""
    own, children = (resource.getrusage(who) for who in
                     (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN))  # fmt: skip
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    start = cpu_seconds()
    yield
    _spent[item.nodeid] += cpu_seconds() - start


def pytest_terminal_summary(terminalreporter, config):
    path = config.getoption("--cpu-times-json")
    if path:
        with open(path, "w") as handle:
            json.dump(dict(_spent), handle, indent=0)
    total = sum(_spent.values())
    terminalreporter.write_line(f"CPU time: {total:.1f} s over {len(_spent)} tests")
    for test, seconds in _spent.most_common(config.getoption("--cpu-times")):
        terminalreporter.write_line(f"  {seconds:7.2f} s  {test}")
