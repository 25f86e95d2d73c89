"""The result in other formats beside ``result.csv``: MAT (MATLAB, through scipy) and
Parquet (through pyarrow), each written from the run's ``result.csv``, the one file a run
streams (so a run that ended on Ctrl-C or held too many rows for memory converts too).

- ``result.mat`` (MATLAB 5, ``scipy.io.savemat``): ``time`` (a column), ``data`` (every
  numeric column as a matrix of doubles, time first), ``names`` (a cell array of the names
  of ``data``'s columns, as in result.csv) and one struct per component whose fields are
  its variables (``result.uav.x`` after ``result = load('result.mat')``; a character that
  a MATLAB name cannot hold becomes ``_``: ``r[1]`` is ``r_1_``).
- ``result.parquet`` (``pyarrow``): one column per result.csv column, of the same name.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..errors import ConfigError, WriteError

#: format -> (file name, module it needs, the package to install)
FORMATS = {
    "csv": ("result.csv", None, None),
    "mat": ("result.mat", "scipy.io", "scipy"),
    "parquet": ("result.parquet", "pyarrow.parquet", "pyarrow"),
}


def check_formats(formats, install: str | None = None) -> None:
    """Raise a one-line :class:`ConfigError` for an unknown format or one whose package is
    missing, before anything runs; ``install``: what the application's users install to
    have them all (an extra of its distribution), named in that error."""
    import importlib

    for name in formats:
        if name not in FORMATS:
            raise ConfigError(f"--format {name}: expected one of {', '.join(FORMATS)}")
        module, package = FORMATS[name][1:]
        if module is None:
            continue
        try:
            importlib.import_module(module)
        except ImportError:
            hint = f"pip install {package}"
            if install is not None:
                hint = f"pip install '{install}' (or {hint})"
            raise ConfigError(f"--format {name} needs {package}, which is not installed: "
                              f"{hint}") from None  # fmt: skip


def write_formats(csv_path: str | Path, formats, install: str | None = None) -> list[Path]:
    """Write ``csv_path``'s result in each of ``formats`` beside it; returns the files
    (``install``: as for :func:`check_formats`)."""
    from fmpy.util import read_csv

    csv_path = Path(csv_path)
    check_formats(formats, install)
    wanted = [name for name in dict.fromkeys(formats) if name != "csv"]
    if not wanted:
        return []
    result = read_csv(str(csv_path))
    written = []
    for name in wanted:
        path = csv_path.with_name(FORMATS[name][0])
        try:
            WRITERS[name](result, path)
        except OSError as error:
            raise WriteError(f"{path}: cannot write ({error.strerror or error})") from None
        written.append(path)
    return written


def matlab_name(text: str) -> str:
    """``text`` as a MATLAB identifier: letters, digits and ``_``, starting with a letter."""
    name = re.sub(r"[^0-9A-Za-z_]", "_", text)
    return name if name[:1].isalpha() else f"x{name}"


def write_mat(result: np.ndarray, path: Path) -> None:
    from scipy.io import savemat

    names = list(result.dtype.names)
    numeric = [n for n in names if result.dtype[n].kind in "biuf"]
    data = np.column_stack([result[n].astype(np.float64) for n in numeric])
    structs: dict[str, dict] = {}
    for name in names[1:]:
        component, _, variable = name.partition(".")
        structs.setdefault(matlab_name(component), {})[matlab_name(variable or component)] = (
            result[name].astype(np.float64) if name in numeric else result[name].astype(str)
        )
    reserved = {"time", "names", "data"}
    content = {f"{k}_" if k in reserved else k: v for k, v in structs.items()}
    content.update(time=result["time"].astype(np.float64), data=data,
                   names=np.array(numeric, dtype=object))  # fmt: skip
    savemat(path, content, oned_as="column", long_field_names=True, do_compression=True)


def write_parquet(result: np.ndarray, path: Path) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.table({name: result[name] for name in result.dtype.names})
    pq.write_table(table, path)


WRITERS = {"mat": write_mat, "parquet": write_parquet}
