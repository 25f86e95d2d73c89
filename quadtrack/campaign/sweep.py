"""``sweep``: run a campaign and write its outputs (the flow of :mod:`quadtrack.campaign`).

The spec is loaded and checked (:mod:`.spec`), its runs become tasks (:mod:`.runner`), the
runs already stored in ``<out>/runs.jsonl`` with the same ``--set`` list and the same base
fingerprint are kept, the others run on an executor (:mod:`.executors`) and each record is
stored as it comes (:mod:`.store`); then the table, summary and figures are written from all
the records (:mod:`.report`).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from orchestrator.engine.run_record import portable_path
from orchestrator.simulation import folder_lock

from .executors import Dask, Sequential
from .report import write_outputs as write_report
from .runner import make_tasks
from .spec import Campaign, load_campaign
from .store import Store, read_store


def write_campaign_json(campaign: Campaign, path: Path) -> None:
    """``campaign.json``: the spec as run."""
    spec = {
        "campaign": portable_path(campaign.source),
        "base": portable_path(campaign.base),
        "runs": campaign.runs,
        "seed": campaign.seed,
        "seeds": campaign.seeds,
        "set": campaign.fixed,
        "vary": [d.key for d in campaign.draws],
        "grid": campaign.grid,
        "success": campaign.success,
        "in_process": campaign.in_process,
    }
    path.write_text(json.dumps(spec, indent=2, default=str) + "\n")


def sweep(
    campaign,
    out=None,
    workers: int = 2,
    scheduler: str | None = None,
    runs: int | None = None,
    save_runs: bool | None = None,
    progress: bool = True,
    stop_after: int | None = None,
    figures: bool = True,
    in_process: bool | None = None,
) -> dict:
    """Run a campaign (a path or a :class:`Campaign`) and write its outputs into ``out``.

    ``workers=0`` runs in this process one after another; otherwise a ``LocalCluster`` of
    ``workers`` processes, or the Dask cluster at ``scheduler``. ``runs`` limits the campaign
    to its first runs (the same runs as in the full campaign). ``stop_after`` stops after that
    many new runs (tests of resume); ``figures=False`` skips the figures; ``in_process``
    (default: the campaign file's ``in_process``) runs the project's models as in-process
    slaves, recorded in each row (a stored run is kept whichever way it ran: the numbers are
    the same). Returns the summary (also ``<out>/summary.json``).
    """
    if not isinstance(campaign, Campaign):
        campaign = load_campaign(campaign)
    out = Path(out) if out is not None else Path("runs") / campaign.name
    with folder_lock(out):  # a second sweep into the folder would store every run twice
        return _sweep(campaign, out, workers, scheduler, runs, save_runs, progress,
                      stop_after, figures, in_process)  # fmt: skip


def _sweep(campaign, out: Path, workers, scheduler, runs, save_runs, progress, stop_after,
           figures, in_process) -> dict:  # fmt: skip
    """:func:`sweep` with ``out``'s lock held."""
    total = campaign.runs if runs is None else min(runs, campaign.runs)
    save = campaign.save_runs if save_runs is None else save_runs
    tasks = make_tasks(campaign, range(total), out if save else None, in_process)
    store_path = out / "runs.jsonl"
    stored = read_store(store_path)
    done = {
        t["index"]: stored[t["index"]]
        for t in tasks
        if t["index"] in stored
        and stored[t["index"]].get("set") == t["set"]
        and stored[t["index"]].get("fingerprint") == t["fingerprint"]
    }
    todo = [t for t in tasks if t["index"] not in done]
    if stop_after is not None:
        todo = todo[:stop_after]
    write_campaign_json(campaign, out / "campaign.json")
    if progress and done:
        print(f"resuming: {len(done)} of {total} runs stored in {store_path}", file=sys.stderr)
    if todo:
        store = Store(store_path)
        executor = Sequential() if workers == 0 and not scheduler else Dask(workers, scheduler)
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=total, initial=len(done), unit="run", desc=campaign.name)
        try:
            for record in executor.run(todo):
                store.add(record)
                done[record["index"]] = record
                if bar is not None:
                    failed = sum(r["status"] != "ok" for r in done.values())
                    bar.set_postfix_str(f"failed {failed}", refresh=False)
                    bar.update(1)
        finally:
            if bar is not None:
                bar.close()
            store.close()
            executor.close()
    records = [done[i] for i in sorted(done)]
    return write_report(campaign, records, out, total, figures)
