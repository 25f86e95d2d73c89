"""``quadtrack export-ssp``: a config as an SSP 1.0 archive that other tools read."""

from __future__ import annotations

from .options import add_fmi_option, add_overrides, examples


def cmd_export_ssp(args) -> int:
    from ..project import load, write_ssp

    path = write_ssp(load(args.config, args.set, args.fmi, stop=args.stop), args.output)
    print(f"SSP written to {path}")
    return 0


def add_commands(sub) -> None:
    export = sub.add_parser(
        "export-ssp", help="write a config as an SSP 1.0 archive (.ssp)",
        epilog=examples("quadtrack export-ssp configs/paper.yaml -o paper.ssp",
                        "quadtrack run paper.ssp --stop 10"),
    )  # fmt: skip
    export.add_argument("config", help="YAML config (or an .ssp to rewrite)")
    export.add_argument("-o", "--output", required=True, help="the .ssp file to write")
    add_overrides(export)
    add_fmi_option(export)
    export.set_defaults(func=cmd_export_ssp)
