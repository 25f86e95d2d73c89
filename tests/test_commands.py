"""Every ``quadtrack`` sub-command, parametrised over the command line's own list (a new
sub-command without a case here fails), each with assertions on what it writes: the figures
decoded (size, not blank), compare's table against each run's metrics, animate's frames, info's
variables against the model description, the SSP's components and its run against the YAML's,
the sweep's records, build's and validate's report of every model.

The mission run is the short one of tests/conftest.py (``short_mission``), shared with
tests/test_mission.py."""

from __future__ import annotations

import argparse
import io
import json
import math
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest
import yaml
from fmpy import read_model_description
from PIL import Image, ImageSequence

from fmus import MODELS
from orchestrator.engine.results import write_csv
from quadtrack.cli import main, make_parser
from quadtrack.mission.metrics import mission_metrics
from quadtrack.mission.outputs import load_run
from tests.helpers.master_fmus import write_chain_config

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "configs" / "paper.yaml"


def subcommands() -> list[str]:
    actions = [a for a in make_parser()._actions if isinstance(a, argparse._SubParsersAction)]
    return sorted(actions[0].choices)


#: the paper's figures at 90 dpi: file -> (width, height) in pixels (figsize x 90)
FIGURES = {
    "fig08_visual_errors.png": (990, 720),
    "fig10_vertical_distance.png": (810, 360),
    "fig11_flight_3d.png": (720, 540),
    "fig12_top_view.png": (630, 630),
    "fig13_attitude.png": (810, 630),
    "fig14_translation.png": (810, 630),
}


def assert_drawn(image: Image.Image, size) -> None:
    """``image`` has ``size`` and is a drawing: some pixels are not the background, in more
    than a few colours (lines, labels and shading, not a blank or single-colour canvas)."""
    assert image.size == tuple(size)
    pixels = np.asarray(image.convert("RGB")).reshape(-1, 3)
    background = np.all(pixels >= 250, axis=1)
    assert 0.02 < 1.0 - background.mean() < 0.9, 1.0 - background.mean()
    assert len(np.unique(pixels[~background], axis=0)) > 20


def out_lines(capsys) -> list[str]:
    return capsys.readouterr().out.splitlines()


def copy_run(folder: Path, dest: Path, rows: slice | None = None) -> Path:
    """The result.csv and run.json of ``folder`` in ``dest`` (``rows``: only those rows)."""
    dest.mkdir(parents=True)
    shutil.copy(folder / "run.json", dest / "run.json")
    if rows is None:
        shutil.copy(folder / "result.csv", dest / "result.csv")
    else:
        write_csv(dest / "result.csv", load_run(folder)[0][rows])
    return dest


# -- the cases, one per sub-command ----------------------------------------------------------


def case_run(request, tmp_path, capsys):
    """The short mission (conftest): every row, run.json, metrics.json, the figures."""
    folder = request.getfixturevalue("short_mission")
    result, spec = load_run(folder)
    assert len(result) == 2401 and result["time"][-1] == pytest.approx(24.0)
    meta = json.loads((folder / "run.json").read_text())
    assert meta["status"] == "completed" and meta["rows"] == 2401
    assert meta["experiment"]["stop"] == 24.0
    metrics = json.loads((folder / "metrics.json").read_text())
    assert metrics["phases"] == [0, 1, 2] and metrics["t_track"] == pytest.approx(14.0, abs=0.011)
    for name, size in FIGURES.items():
        assert_drawn(Image.open(folder / name), size)


def case_plot(request, tmp_path, capsys):
    """Figures and metrics.json redrawn from result.csv and run.json alone."""
    source = request.getfixturevalue("short_mission")
    folder = copy_run(source, tmp_path / "again")
    assert main(["plot", str(folder)]) == 0
    assert out_lines(capsys) == [f"figures, metrics.json and report.html written to {folder}"]
    assert "<html" in (folder / "report.html").read_text()[:2000].lower()
    for name, size in FIGURES.items():
        assert_drawn(Image.open(folder / name), size)
        # the same drawing as the run's own (the same data, the same code path)
        assert np.array_equal(np.asarray(Image.open(folder / name)),
                              np.asarray(Image.open(source / name))), name  # fmt: skip
    assert json.loads((folder / "metrics.json").read_text()) == json.loads(
        (source / "metrics.json").read_text()
    )


def case_compare(request, tmp_path, capsys):
    """The table holds each run's metrics (the whole run against its first 20 s)."""
    source = request.getfixturevalue("short_mission")
    first = copy_run(source, tmp_path / "whole")
    second = copy_run(source, tmp_path / "first20", rows=slice(0, 2001))
    out = tmp_path / "cmp"
    assert main(["compare", str(first), str(second), "--out", str(out)]) == 0
    lines = out_lines(capsys)
    assert lines[0].split() == ["metric", "whole", "first20"]
    assert lines[-1] == f"figure: {out / 'compare.png'}"
    table = {line.split()[0]: line.split()[1:] for line in lines[1:-1]}
    expected = {label: mission_metrics(*load_run(folder)) for label, folder in
                (("whole", first), ("first20", second))}  # fmt: skip
    names = [k for k in expected["whole"] if k != "phases"]
    assert list(table) == names
    differ = 0
    for name in names:
        shown = [float(cell) for cell in table[name]]
        for value, label in zip(shown, ("whole", "first20")):
            want = expected[label][name]
            if want is None or (isinstance(want, float) and math.isnan(want)):
                assert math.isnan(value), name
            else:
                assert value == pytest.approx(want, rel=1e-4, abs=1e-12), (name, label)
        differ += shown[0] != shown[1] and not all(math.isnan(v) for v in shown)
    assert differ >= 5  # the settled windows differ: the table is not one run twice
    assert_drawn(Image.open(out / "compare.png"), (810, 810))


def case_animate(request, tmp_path, capsys):
    """One frame every speed / fps = 4 s of the 24 s run: 7 frames of 10 x 4.6 in at 100 dpi,
    each a drawing, the UAV and the title moving between them."""
    folder = request.getfixturevalue("short_mission")
    gif = tmp_path / "a.gif"
    assert main(["animate", str(folder), "--out", str(gif), "--fps", "2", "--speed", "8"]) == 0
    assert out_lines(capsys) == [f"animation written to {gif}"]
    image = Image.open(gif)
    assert image.format == "GIF" and image.n_frames == 7
    frames = [np.asarray(frame.convert("RGB")) for frame in ImageSequence.Iterator(image)]
    for frame in frames:
        assert_drawn(Image.fromarray(frame), (1000, 460))
    for a, b in zip(frames, frames[1:]):
        assert np.mean(np.any(a != b, axis=2)) > 0.001  # something moved


def case_view(request, tmp_path, capsys):
    """The short mission's page served on a free port: the address first, the page and the
    run's own run.json over HTTP, then Ctrl-C ends it with 130 (tests/test_live_server.py
    tests the server itself)."""
    from tests.live_helpers import Served

    folder = request.getfixturevalue("short_mission")
    served = Served("view", str(folder), "--port", "0")
    try:
        assert served.first.startswith("view: http://127.0.0.1:")
        status, body = served.request("/")
        assert status == 200 and b"quadtrack" in body
        status, body = served.request("/run/run.json")
        assert status == 200 and json.loads(body) == json.loads((folder / "run.json").read_text())
        status, _out, _err = served.interrupt()
        assert status == 130
    finally:
        served.kill()


def case_info(request, tmp_path, capsys):
    """Every variable of the Quadrotor's model description, by name, with its causality."""
    from fmus.fmi.build import fmu_path

    assert main(["info", "Quadrotor"]) == 0
    text = capsys.readouterr().out
    description = read_model_description(str(fmu_path("Quadrotor")))
    words = set(text.split())
    missing = [v.name for v in description.modelVariables if v.name not in words]
    assert not missing and "Quadrotor" in text
    for causality in {v.causality for v in description.modelVariables}:
        assert causality in text


def case_export_ssp(request, tmp_path, capsys):
    """The SSP names every component of the config and holds its FMUs; ``quadtrack run
    FILE.ssp`` gives the YAML run's result."""
    from quadtrack import load, run

    ssp = tmp_path / "paper.ssp"
    assert main(["export-ssp", str(PAPER), "-o", str(ssp), "--stop", "0.05"]) == 0
    assert out_lines(capsys) == [f"SSP written to {ssp}"]
    system = load(PAPER, stop=0.05)
    with zipfile.ZipFile(ssp) as archive:
        names = archive.namelist()
        ssd = archive.read("SystemStructure.ssd").decode()
    for component in system.components:
        assert f'name="{component.name}"' in ssd
    assert sum(name.endswith(".fmu") for name in names) == len({c.fmu.name for c in
                                                                 system.components})  # fmt: skip
    out = tmp_path / "from_ssp"
    assert main(["run", str(ssp), "--quiet", "--out", str(out)]) == 0
    from_ssp, _ = load_run(out)
    direct = run(PAPER, stop=0.05)
    assert from_ssp.dtype.names == direct.dtype.names and len(direct) == 6
    for name in direct.dtype.names:
        assert np.array_equal(from_ssp[name], direct[name]), name


def case_sweep(request, tmp_path, capsys):
    """Two runs of a campaign on the paper config, in process: both recorded with their
    draws, and the summary written."""
    spec = tmp_path / "campaign.yaml"
    spec.write_text(yaml.safe_dump({
        "base": str(PAPER), "runs": 2, "seed": 3,
        "set": {"experiment.stop": 0.05, "mission.figures": False},
        "vary": {"uav.m": {"dist": "uniform", "relative": 0.1}},
    }))  # fmt: skip
    out = tmp_path / "sweep"
    args = ["sweep", str(spec), "--workers", "0", "--out", str(out), "--in-process"]
    assert main(args) == 0
    assert out_lines(capsys)[-1] == (
        f"2 runs (ok 2, failed 0, invalid 0, crashed 0); success 0/2; {out}/summary.md"
    )  # 0.05 s: no lock, no success
    records = [json.loads(line) for line in (out / "runs.jsonl").read_text().splitlines()]
    assert sorted(r["index"] for r in records) == [0, 1]
    masses = [r["params"]["uav.m"] for r in records]
    assert all(0.7475 * 0.9 <= m <= 0.7475 * 1.1 for m in masses) and masses[0] != masses[1]
    assert all(r["status"] == "ok" and r["metrics"]["phases"] == [0] for r in records)
    assert (out / "summary.md").read_text().count("\n") > 3


def case_build(request, tmp_path, capsys):
    """Every model is reported with its FMU, each an archive of that model; a second build
    finds them all up to date."""
    assert main(["build"]) == 0
    first = out_lines(capsys)
    assert main(["build"]) == 0
    second = out_lines(capsys)
    assert [line.split()[0] for line in first] == list(MODELS)
    for line in second:
        name, *state, path = line.split()
        assert state == ["up", "to", "date"], line
        with zipfile.ZipFile(path) as archive:
            xml = archive.read("modelDescription.xml").decode()
        assert f'modelName="{name}"' in xml


def case_validate(request, tmp_path, capsys):
    assert main(["validate"]) == 0
    lines = out_lines(capsys)
    rows = {line.split()[0]: line.split() for line in lines[1:-1]}
    assert list(rows) == list(MODELS)
    for name, cells in rows.items():
        assert cells[1:3] == ["ok", "ok"], (name, cells)
    assert lines[-1] == f"{len(MODELS)} of {len(MODELS)} FMI 2.0 FMUs valid"


CASES = {
    "run": case_run, "plot": case_plot, "compare": case_compare, "animate": case_animate,
    "view": case_view, "info": case_info, "export-ssp": case_export_ssp, "sweep": case_sweep,
    "build": case_build, "validate": case_validate,
}  # fmt: skip


def test_every_subcommand_has_a_case():
    assert sorted(CASES) == subcommands()


@pytest.mark.parametrize("command", subcommands())
def test_every_subcommand(command, request, tmp_path, capsys):
    assert command in CASES, f"no test case for 'quadtrack {command}' (tests/test_commands.py)"
    CASES[command](request, tmp_path, capsys)


def test_a_run_without_a_mission_is_plotted_compared_and_animated(test_fmus, tmp_path, capsys):
    """The generic path of plot, compare and animate: the time-series figure of every
    recorded variable (decoded: 9 x 2.2 in per component at 80 dpi)."""
    config = write_chain_config(tmp_path / "plain.yaml", test_fmus)
    out = tmp_path / "out"
    assert main(["run", str(config), "--quiet", "--out", str(out)]) == 0
    assert main(["plot", str(out)]) == 0
    assert_drawn(Image.open(out / "time_series.png"), (720, 352))
    assert main(["compare", str(out), str(out), "--out", str(tmp_path / "cmp")]) == 0
    assert_drawn(Image.open(tmp_path / "cmp" / "compare.png"), (720, 352))
    assert "not every run has a mission" in capsys.readouterr().out
    buffer = io.BytesIO((out / "time_series.png").read_bytes())
    (out / "time_series.png").unlink()
    assert main(["animate", str(out)]) == 0
    assert "no mission in this run" in capsys.readouterr().out
    assert (out / "time_series.png").read_bytes() == buffer.getvalue()


def test_plot_of_a_result_with_nan_rows_prints_no_python_warning(short_mission, tmp_path,
                                                                 capsys):  # fmt: skip
    """NaN rows (a run that diverged, then recorded on) make numpy warn in the metrics and
    matplotlib in the figures: plot and compare print their results and nothing else."""
    result = load_run(short_mission)[0].copy()
    for name in result.dtype.names[1:]:
        if result.dtype[name].kind == "f":
            result[name][100:400] = np.nan
    folder = copy_run(short_mission, tmp_path / "nan")
    write_csv(folder / "result.csv", result)
    assert main(["plot", str(folder)]) == 0
    assert main(["compare", str(folder), str(short_mission), "--out", str(tmp_path / "c")]) == 0
    err = capsys.readouterr().err
    assert "Warning" not in err and "warning" not in err, err
