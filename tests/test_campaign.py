"""Campaigns: deterministic runs, Dask == sequential, failures recorded, resume."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
import yaml

from orchestrator.errors import ValidationError
from quadtrack import run
from quadtrack.campaign.report import table_rows
from quadtrack.campaign.spec import EXECUTION_COLUMNS, format_value, load_campaign
from quadtrack.campaign.store import read_store
from quadtrack.campaign.sweep import sweep
from quadtrack.cli import main
from quadtrack.mission.metrics import mission_metrics

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "configs" / "paper.yaml"
STOP = 2.0  # a very short mission: ~0.5 s a run


def write_spec(folder: Path, **changes) -> Path:
    data = {
        "base": str(PAPER),
        "runs": 4,
        "seed": 11,
        "set": {"experiment.stop": STOP, "mission.figures": False},
        "vary": {
            "uav.m": {"dist": "uniform", "relative": 0.15},
            "uav.Jr": {"dist": "normal", "relative": 0.05},
            "target.psit0": {"dist": "uniform", "low": -3.0, "high": 3.0},
        },
        "grid": {"target.speed": [0.6, 1.2]},
    }
    data.update(changes)
    path = folder / "campaign.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def comparable(rows):
    return [{k: v for k, v in r.items() if k not in EXECUTION_COLUMNS} for r in rows]


def table(out: Path):
    campaign = load_campaign(out.parent / "campaign.yaml")
    records = [read_store(out / "runs.jsonl")[i] for i in sorted(read_store(out / "runs.jsonl"))]
    return comparable(table_rows(campaign, records))


# -- the spec -------------------------------------------------------------------------------


def test_runs_derive_from_campaign_seed_and_index(tmp_path):
    campaign = load_campaign(write_spec(tmp_path))
    first = [campaign.run_spec(i) for i in range(4)]
    again = [load_campaign(write_spec(tmp_path)).run_spec(i) for i in range(4)]
    assert first == again
    assert len({r["seed"] for r in first}) == 4  # a seed per run
    assert [r["params"]["target.speed"] for r in first] == [0.6, 1.2, 0.6, 1.2]  # grid cycles
    for r in first:
        assert 0.65 * 1.15 * 0.85 <= r["params"]["uav.m"] <= 0.65 * 1.15 * 1.15  # around base
        assert -3.0 <= r["params"]["target.psit0"] <= 3.0
    # a run depends on its index only: the first runs of a longer campaign are the same runs
    longer = load_campaign(write_spec(tmp_path, runs=8))
    assert [longer.run_spec(i) for i in range(4)] == first
    assert "--set uav.m=" in campaign.command(first[0]["set"])


@pytest.mark.parametrize("value", [6e-05, 0.7475, 1e-7, 3, True, 1.5e20, -2.5e-12])
def test_set_text_reads_back_exactly(value):
    from orchestrator.config.yaml_text import parse_value

    assert parse_value(format_value(value)) == value


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"runz": 3}, "runz: unknown key (did you mean runs?)"),
        ({"runs": 0}, "runs: expected a positive integer"),
        ({"vary": {"uav.m": {"dist": "uniform"}}}, "vary.uav.m: expected exactly one of"),
        ({"vary": {"uav.m": {"dist": "gauss", "sigma": 1}}}, "vary.uav.m.dist: expected one of"),
        ({"vary": {"uav.mm": {"dist": "uniform", "relative": 0.1}}}, "did you mean m?"),
        ({"vary": {"uav.x": {"dist": "uniform", "relative": 0.1}}}, "expected a parameter or"),
        ({"grid": {"target.speed": 1.0}}, "grid.target.speed: expected a non-empty list"),
        ({"base": "nowhere.yaml"}, "base: expected a readable config file"),
    ],
)
def test_spec_errors_are_one_line_with_file_and_key(tmp_path, changes, message):
    path = write_spec(tmp_path, **changes)
    with pytest.raises(ValidationError) as caught:
        load_campaign(path)
    lines = str(caught.value).splitlines()
    assert any(line.startswith(f"{path}: ") and message in line for line in lines), lines


# -- execution ------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def sequential(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sequential")
    write_spec(folder)
    summary = sweep(folder / "campaign.yaml", out=folder / "out", workers=0, progress=False)
    return folder / "out", summary


def test_dask_local_cluster_gives_the_sequential_table(sequential, tmp_path):
    out, _ = sequential
    write_spec(tmp_path)
    sweep(
        tmp_path / "campaign.yaml", out=tmp_path / "out", workers=2, progress=False, figures=False
    )
    workers = {json.loads(line)["worker"] for line in open(tmp_path / "out" / "runs.jsonl")}
    assert len(workers) == 2  # two worker processes ran the runs
    assert table(tmp_path / "out") == table(out)


def test_outputs_and_reproducing_a_run_alone(sequential):
    out, summary = sequential
    assert summary["runs_completed"] == 4 and summary["statuses"]["ok"] == 4
    for name in ("runs.csv", "runs.parquet", "summary.json", "summary.md", "runs.jsonl"):
        assert (out / name).is_file()
    assert (out / "figures" / "error_distribution.png").is_file()
    assert (out / "figures" / "vs_uav_m.png").is_file()
    import pyarrow.parquet as pq

    parquet = pq.read_table(out / "runs.parquet").to_pylist()
    assert [r["index"] for r in parquet] == [0, 1, 2, 3]
    assert {"uav.m", "seed", "status", "error", "control_effort", "command"} <= set(parquet[0])
    assert "control_effort" in summary["metrics"]
    assert "| control_effort |" in (out / "summary.md").read_text()
    # run 2 alone, from its --set list (what `quadtrack run BASE --set ...` does)
    record = read_store(out / "runs.jsonl")[2]
    result = run(PAPER, set=record["set"])
    alone = mission_metrics(result)
    for name, value in record["metrics"].items():
        if isinstance(value, float):
            assert value == alone[name], name
        elif value is None:
            assert isinstance(alone[name], float) and math.isnan(alone[name]), name


def test_a_failing_run_is_recorded_and_the_others_complete(tmp_path):
    path = write_spec(tmp_path, vary={}, grid={"uav.m": [0.65, -1.0]}, runs=3)
    summary = sweep(path, out=tmp_path / "out", workers=0, progress=False, figures=False)
    records = read_store(tmp_path / "out" / "runs.jsonl")
    assert [records[i]["status"] for i in range(3)] == ["ok", "failed", "ok"]
    assert "uav" in records[1]["error"] and "m" in records[1]["error"]
    assert records[1]["metrics"] == {}
    assert summary["statuses"] == {"ok": 2, "failed": 1, "invalid": 0, "crashed": 0}
    assert summary["failures"][0]["index"] == 1
    assert "run 1 (failed)" in (tmp_path / "out" / "summary.md").read_text()


def test_an_invalid_value_is_recorded_as_invalid(tmp_path):
    path = write_spec(tmp_path, vary={}, grid={"uav.n_substeps": [1, 0.5]}, runs=2)
    sweep(path, out=tmp_path / "out", workers=0, progress=False, figures=False)
    records = read_store(tmp_path / "out" / "runs.jsonl")
    assert records[0]["status"] == "ok"
    assert records[1]["status"] == "invalid" and "n_substeps" in records[1]["error"]


def test_resume_runs_only_the_missing_runs(sequential, tmp_path):
    path = write_spec(tmp_path)
    out = tmp_path / "out"
    sweep(
        path, out=out, workers=0, progress=False, stop_after=2, figures=False
    )  # interrupted after 2
    first = read_store(out / "runs.jsonl")
    assert sorted(first) == [0, 1]
    with open(out / "runs.jsonl", "a") as handle:
        handle.write('{"index": 3, "se')  # a line torn by the interruption
    summary = sweep(path, out=out, workers=0, progress=False, figures=False)
    lines = (out / "runs.jsonl").read_text().splitlines()
    assert len(lines) == 5  # 2 kept, the torn line, 2 new
    stored = read_store(out / "runs.jsonl")
    assert sorted(stored) == [0, 1, 2, 3]
    assert stored[0] == first[0] and stored[1] == first[1]  # not rerun
    assert len({r["fingerprint"] for r in stored.values()}) == 1
    assert summary["runs_completed"] == 4
    assert table(out) == table(sequential[0])
    # a changed spec reruns the runs whose overrides changed, and only those
    changed = write_spec(tmp_path, grid={"target.speed": [0.6, 1.0]})
    sweep(changed, out=out, workers=0, progress=False, figures=False)
    assert len((out / "runs.jsonl").read_text().splitlines()) == 7  # runs 1 and 3 again


def test_in_process_runs_give_the_table_of_the_fmus(sequential, tmp_path):
    """``in_process: true`` (or ``--in-process``): the same records, said in each row."""
    out, _ = sequential
    write_spec(tmp_path, in_process=True)
    sweep(tmp_path / "campaign.yaml", out=tmp_path / "out", workers=0, progress=False,
          figures=False)  # fmt: skip
    stored = read_store(tmp_path / "out" / "runs.jsonl")
    assert {r["in_process"] for r in stored.values()} == {True}
    assert {r["in_process"] for r in read_store(out / "runs.jsonl").values()} == {False}
    assert table(tmp_path / "out") == table(out)


def test_cli_sweep_in_process(tmp_path):
    path = write_spec(tmp_path, runs=1, grid={}, vary={})
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--workers", "0", "--out", str(out), "--in-process"]) == 0
    assert [r["in_process"] for r in read_store(out / "runs.jsonl").values()] == [True]


def test_cli_sweep(tmp_path, capsys):
    path = write_spec(tmp_path, runs=2, grid={}, vary={})
    status = main(["sweep", str(path), "--workers", "0", "--out", str(tmp_path / "out")])
    assert status == 0
    assert "2 runs (ok 2" in capsys.readouterr().out
    assert main(["sweep", str(write_spec(tmp_path, seeds="never")), "--workers", "0"]) == 2
    assert "seeds: expected one of random, base" in capsys.readouterr().err


@pytest.mark.parametrize("kind", ["Binary", "Clock"])
def test_a_binary_or_a_clock_cannot_be_varied(kind):
    """No value can be drawn for an FMI 3.0 Binary or Clock: refused at load, by name."""
    from types import SimpleNamespace

    from orchestrator.structure import Variable
    from quadtrack.campaign.spec import _base_value

    var = Variable("c", "v", kind, "input", "discrete", 1)
    comp = SimpleNamespace(name="c", variables={"v": var}, values=())
    system = SimpleNamespace(components=[comp], component=lambda name: comp)
    value, integer, problem = _base_value(system, "c.v")
    assert problem == f"expected a variable a value can be drawn for, c.v is a {kind}"
    var = Variable("c", "v", "Float64", "input", "continuous", 1)
    comp.variables["v"] = var
    comp.description = SimpleNamespace(modelVariables=[SimpleNamespace(name="v", start="0.5")])
    assert _base_value(system, "c.v")[2] is None


def test_a_second_sweep_into_a_busy_folder_is_refused(tmp_path, capsys):
    """Two sweeps into one --out would both run and store every run twice: the second is
    refused in one line (exit 2) and writes nothing."""
    from orchestrator.simulation import folder_lock

    campaign = tmp_path / "c.yml"
    paper = Path(__file__).resolve().parents[1] / "configs" / "paper.yaml"
    campaign.write_text(f"base: {paper}\nruns: 1\n")
    out = tmp_path / "out"
    with folder_lock(out):  # the first sweep holds it (flock: per open file, also in-process)
        status = main(["sweep", str(campaign), "--workers", "0", "--out", str(out)])
        assert status == 2
        err = capsys.readouterr().err
        assert err.strip() == f"error: {out}: another run is writing to this folder (pid " \
            f"{__import__('os').getpid()})"  # fmt: skip
        assert sorted(p.name for p in out.iterdir()) == [".lock"]


def test_a_ctrl_c_while_the_dask_cluster_starts_is_not_lost(monkeypatch):
    """SIGINT is ignored while the workers spawn (they must not see it) but blocked too: a
    Ctrl-C then stays pending and stops the sweep once the handler is back, closing the
    cluster (it was lost)."""
    import signal
    import threading

    import distributed

    from quadtrack.campaign.executors import Dask

    closed = []

    class Cluster:  # starts "for seconds": the signal arrives meanwhile
        def __init__(self, **options):
            # to the main thread: a terminal's Ctrl-C goes to the process, and the kernel gives it
            # to a thread that does not block it; `quadtrack sweep` has only the main thread
            # when the cluster starts, but an xdist worker has more (which would take it)
            signal.pthread_kill(threading.main_thread().ident, signal.SIGINT)

        def close(self, timeout=None):
            closed.append(True)

    class Client:
        def __init__(self, cluster):
            pass

        def close(self, timeout=None):
            pass

    monkeypatch.setattr(distributed, "LocalCluster", Cluster)
    monkeypatch.setattr(distributed, "Client", Client)
    # Python's own Ctrl-C handler, as a command has it (a pytest-xdist worker ignores SIGINT)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            Dask(1, None)
    finally:
        signal.signal(signal.SIGINT, previous)
    assert closed == [True]
    assert signal.SIGINT not in signal.pthread_sigmask(signal.SIG_BLOCK, set())  # unblocked
