"""A finished run's folder as the live view's source (``quadtrack view``) and the report's.

:func:`replay_hello` reads ``result.csv`` and ``run.json`` (:func:`quadtrack.mission.
outputs.load_run`) into what the feed of a live run would have sent: the hello (columns,
the mission's spec, the camera's parameters), the rows and the run's record.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..mission.outputs import load_run
from .hub import record_summary
from .report import read_record


def replay_hello(folder: Path) -> tuple[dict, np.ndarray, dict]:
    """``(hello, rows, record)`` of the run in ``folder`` (a ConfigError, one line, when it
    is not a run's folder)."""
    result, spec = load_run(folder)
    record = read_record(folder)
    names = list(result.dtype.names)
    block = np.column_stack([np.asarray(result[n], dtype=np.float64) for n in names])
    camera = None
    values = record.get("component_values")
    if spec is not None and isinstance(values, dict):
        camera = values.get(spec.roles.get("camera"))
    hello = {
        "config": Path(str(record.get("config") or folder.name)).name,
        "names": names,
        "units": [""] * len(names),
        "mission": None if spec is None else spec.as_dict(),
        "camera": camera if isinstance(camera, dict) else None,
        "start": float(block[0, 0]),
        "stop": float(block[-1, 0]),
    }
    return hello, block, record_summary(record)
