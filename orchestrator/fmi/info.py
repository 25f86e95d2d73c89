"""What ``quadtrack info`` prints of an FMU: its identity, the capability flags that matter to
a fixed-step master, and its variables."""

from __future__ import annotations

#: Co-simulation capability flags shown, with what each means for this master.
FLAGS = {
    "needsExecutionTool": "needs its execution tool installed (a pythonfmu FMU: Python with "
    "the packages it imports)",
    "canBeInstantiatedOnlyOncePerProcess": "one instance per process: a system may use it once",
    "canHandleVariableCommunicationStepSize": "may be stepped with varying steps (this master "
    "always steps a component with the same step, multiple x base step)",
}


def describe(description, path) -> list[str]:
    """The lines ``quadtrack info`` prints for the model description of the FMU ``path``."""
    d = description
    lines = [f"{d.modelName}  (FMI {d.fmiVersion}, {d.generationTool or 'unknown tool'})"]
    lines.append(f"file: {path}")
    if d.description:
        lines.append(d.description)
    if d.defaultExperiment is not None:
        e = d.defaultExperiment
        lines.append(
            f"default experiment: start {e.startTime}, stop {e.stopTime}, step {e.stepSize}"
        )
    cs = d.coSimulation
    for flag, meaning in FLAGS.items():
        if getattr(cs, flag, False):
            lines.append(f"{flag}: {meaning}")
    lines.append(
        f"{'name':20s} {'causality':11s} {'variability':11s} {'type':11s} {'start':>12s} "
        f"{'unit':8s} description"
    )
    for v in d.modelVariables:
        unit = v.unit or (v.declaredType.unit if v.declaredType is not None else "") or ""
        start = "" if v.start is None else str(v.start)
        text = v.description or ""
        items = getattr(v.declaredType, "items", None) if v.type == "Enumeration" else None
        if items:
            text = f"{text} [{', '.join(f'{i.value} {i.name}' for i in items)}]".strip()
        lines.append(
            f"{v.name:20s} {v.causality:11s} {v.variability:11s} {v.type:11s} {start:>12s} "
            f"{unit:8s} {text}"
        )
    return lines
