"""``quadtrack build``, ``validate`` and ``info``: the project's FMUs and anyone's."""

from __future__ import annotations

from .options import add_fmi_option, examples


def cmd_build(args) -> int:
    from fmus.fmi.build import build_all

    for result in build_all(args.build_dir, force=args.force, fmi=args.fmi):
        state = "built" if result.rebuilt else "up to date"
        print(f"{result.model_name:24s} {state:11s} {result.path}")
    return 0


def cmd_validate(args) -> int:
    from ..project import validate_fmus

    rows = validate_fmus(args.build_dir, fmi=args.fmi)
    print(f"{'FMU':24s} {'model description':20s} {'0.1 s alone':14s} {'wall [ms]':>9s}")
    for row in rows:
        described = "ok" if not row["problems"] else f"{len(row['problems'])} problem(s)"
        print(
            f"{row['model']:24s} {described:20s} {row['run'][:14]:14s} {1000 * row['seconds']:9.1f}"
        )
        for problem in row["problems"]:
            print(f"    {problem}")
        if row["run"] != "ok":
            print(f"    {row['run']}")
    failed = [r for r in rows if r["problems"] or r["run"] != "ok"]
    print(f"{len(rows) - len(failed)} of {len(rows)} FMI {args.fmi}.0 FMUs valid")
    return 1 if failed else 0


def cmd_info(args) -> int:
    from pathlib import Path

    from orchestrator.errors import ConfigError
    from orchestrator.fmi.archive import unpacked
    from orchestrator.fmi.info import describe

    from ..project import models

    target = args.fmu
    known = models(args.fmi)
    if str(target).lower().endswith(".ssp"):
        raise ConfigError(f"{target}: an SSP (a system of FMUs), expected an FMU; "
                          "quadtrack run runs an SSP")  # fmt: skip
    if target in known:
        target = known[target]()
    elif not Path(target).exists():
        from orchestrator.problems import close

        raise ConfigError(f"{target}: no such FMU file and not one of the project's models "
                          f"({', '.join(sorted(known))}){close(target, known)}")  # fmt: skip
    _folder, description = unpacked(Path(target))
    print("\n".join(describe(description, target)))
    return 0


def add_commands(sub) -> None:
    build = sub.add_parser("build", help="build every FMU (only what changed)",
                           epilog=examples("quadtrack build", "quadtrack build --fmi 3 --force"))
    build.add_argument("--build-dir", default=None, help="default: build/fmus (FMI 3: build/fmi3)")
    add_fmi_option(build)
    build.add_argument("--force", action="store_true", help="rebuild even if up to date")
    build.set_defaults(func=cmd_build)

    validate = sub.add_parser("validate", help="build, validate and briefly run every FMU",
                              epilog=examples("quadtrack validate --fmi 3"))
    validate.add_argument("--build-dir", default=None, help="default: build/fmus or build/fmi3")
    add_fmi_option(validate)
    validate.set_defaults(func=cmd_validate)

    info = sub.add_parser("info", help="print an FMU's variables",
                          epilog=examples("quadtrack info Quadrotor --fmi 3",
                                          "quadtrack info path/to/BouncingBall.fmu"))
    info.add_argument("fmu", help="a project model name (e.g. Quadrotor) or a path to an .fmu")
    add_fmi_option(info)
    info.set_defaults(func=cmd_info)
