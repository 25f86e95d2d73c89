"""``quadtrack sweep``: a Monte Carlo or parameter campaign on Dask (docs/campaigns.md)."""

from __future__ import annotations

from .options import add_overrides, count, examples


def cmd_sweep(args) -> int:
    from ..campaign.spec import load_campaign
    from ..campaign.sweep import sweep

    summary = sweep(
        load_campaign(args.campaign, args.set, args.stop),
        out=args.out,
        workers=args.workers,
        scheduler=args.scheduler,
        runs=args.runs,
        save_runs=True if args.save_runs else None,
        in_process=True if args.in_process else None,
    )
    statuses = ", ".join(f"{k} {v}" for k, v in summary["statuses"].items())
    print(
        f"{summary['runs_completed']} runs ({statuses}); success {summary['successes']}/"
        f"{summary['runs_completed']}; {summary['out']}/summary.md"
    )
    return 0


def add_commands(sub) -> None:
    sweep = sub.add_parser(
        "sweep", help="run a Monte Carlo / parameter campaign on Dask",
        epilog=examples("quadtrack sweep configs/campaign_uncertainty.yaml --workers 4",
                        "quadtrack sweep configs/campaign_uncertainty.yaml --runs 10 "
                        "--in-process --workers 0",
                        "quadtrack sweep configs/campaign_uncertainty.yaml --stop 60 "
                        "--set mission.figures=false --out runs/short"),
    )  # fmt: skip
    sweep.add_argument("campaign", help="campaign YAML (docs/campaigns.md)")
    sweep.add_argument(
        "--workers", type=count(0), default=2, help="local worker processes; 0: here"
    )
    sweep.add_argument("--scheduler", default=None, help="tcp://host:port of a Dask cluster")
    sweep.add_argument("--out", default=None, help="output folder (default: runs/<name>)")
    sweep.add_argument(
        "--runs", type=count(1), default=None, help="only the first N runs of the spec"
    )
    add_overrides(sweep, "override experiment.stop [s] of every run")
    sweep.add_argument("--save-runs", action="store_true", help="write each run's result folder")
    sweep.add_argument(
        "--in-process",
        action="store_true",
        help="run the project's models in process, without FMI (the same numbers, faster)",
    )
    sweep.set_defaults(func=cmd_sweep)
