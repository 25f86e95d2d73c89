"""Every file in configs/ loads and runs (a new config is covered by being there): each config
through the FMUs for 0.1 s, each part of configs/parts/ on the idealized paper config as its
comment says (``extends: [paper_ideal.yaml, parts/X.yaml]``), each campaign file loaded as a
campaign with its first run made through the campaign's own runner (shortened to 0.1 s)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from orchestrator.config.yaml_text import read_yaml
from quadtrack import load, simulate

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "configs"
STOP = 0.1  # a few camera frames (30 Hz) and every component's step at its rate


def is_campaign(path: Path) -> bool:
    raw = read_yaml(path)
    return "base" in raw and "runs" in raw


FILES = sorted(p.name for p in CONFIGS.glob("*.yaml"))
PARTS = sorted(p.name for p in (CONFIGS / "parts").glob("*.yaml"))


def test_the_folder_has_configs_campaigns_and_parts():
    assert "paper.yaml" in FILES and any(is_campaign(CONFIGS / f) for f in FILES) and PARTS


def check_run(system, result, info):
    """A completed run of STOP seconds: every row, every component's columns, finite Reals."""
    assert info["status"] == "completed" and info["phase"] == "completed", info.get("message")
    exp = system.experiment
    assert len(result) == exp.ticks // system.record_every + 1
    assert result["time"][0] == exp.start
    assert result["time"][-1] == pytest.approx(exp.start + STOP)
    names = {c.name for c in system.components}
    assert {v.component for v in system.record} <= names and system.record
    assert [f"{v.component}.{v.name}" for v in system.record] == list(result.dtype.names[1:])
    for name in result.dtype.names:
        assert np.all(np.isfinite(result[name])), name


@pytest.mark.parametrize("name", [f for f in FILES if not is_campaign(CONFIGS / f)])
def test_every_config_loads_and_runs(name):
    system = load(CONFIGS / name, stop=STOP)
    result, info = simulate(system)
    check_run(system, result, info)


@pytest.mark.parametrize("part", PARTS)
def test_every_part_runs_on_the_idealized_paper_config(part, tmp_path):
    config = tmp_path / f"paper_ideal_with_{part}"
    config.write_text(f"extends: [{CONFIGS / 'paper_ideal.yaml'}, {CONFIGS / 'parts' / part}]\n")
    system = load(config, stop=STOP)
    added = set(read_yaml(CONFIGS / "parts" / part).get("components", {}))
    assert added <= {c.name for c in system.components}
    result, info = simulate(system)
    check_run(system, result, info)


@pytest.mark.parametrize("name", [f for f in FILES if is_campaign(CONFIGS / f)])
def test_every_campaign_loads_and_its_first_run_runs(name):
    from quadtrack.campaign.runner import execute_run, make_tasks
    from quadtrack.campaign.spec import load_campaign

    campaign = load_campaign(CONFIGS / name)
    assert campaign.runs >= 1 and (campaign.draws or campaign.grid)
    task = make_tasks(campaign, [0])[0]
    drawn = task["params"]
    assert drawn and all(any(item.startswith(f"{key}=") for item in task["set"]) for key in drawn)
    task["set"] = [*task["set"], f"experiment.stop={STOP}"]
    record = execute_run(task)
    assert record["status"] == "ok", record["error"]
    assert record["metrics"] and record["index"] == 0
    # the run used the drawn values: the base config loaded with the run's set has them
    system = load(task["config"], task["set"])
    components = {c.name: dict(c.values) for c in system.components}
    checked = 0
    for key, value in drawn.items():
        component, _, variable = key.partition(".")
        if component in components:
            assert float(components[component][variable]) == pytest.approx(value, rel=1e-6), key
            checked += 1
    assert checked >= 1
