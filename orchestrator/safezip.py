"""Safe extraction of FMU and SSP archives (zip files from anywhere).

An entry with an absolute path, a ``..`` component, a drive letter or a symbolic link is
rejected before anything is written, so that an archive can never write outside its folder.
"""

from __future__ import annotations

import stat
import zipfile
from pathlib import Path, PurePosixPath

from .errors import FmuError


def check_member(archive: Path, info: zipfile.ZipInfo) -> None:
    name = info.filename.replace("\\", "/")
    path = PurePosixPath(name)
    if path.is_absolute() or name.startswith("/") or (len(name) > 1 and name[1] == ":"):
        raise FmuError(f"{archive}: unsafe archive entry {info.filename!r} (absolute path)")
    if ".." in path.parts:
        raise FmuError(f"{archive}: unsafe archive entry {info.filename!r} (leaves the folder)")
    mode = info.external_attr >> 16
    if stat.S_ISLNK(mode):
        raise FmuError(f"{archive}: unsafe archive entry {info.filename!r} (symbolic link)")


def safe_extract(archive: str | Path, folder: str | Path) -> Path:
    """Extract ``archive`` into ``folder`` after checking every entry; return the folder."""
    archive, folder = Path(archive), Path(folder)
    try:
        with zipfile.ZipFile(archive) as zf:
            members = zf.infolist()
            for info in members:
                check_member(archive, info)
            folder.mkdir(parents=True, exist_ok=True)
            root = folder.resolve()
            for info in members:
                target = (folder / info.filename).resolve()
                if root != target and root not in target.parents:
                    raise FmuError(f"{archive}: unsafe archive entry {info.filename!r}")
            zf.extractall(folder)
    except zipfile.BadZipFile:
        raise FmuError(f"{archive}: not a zip archive (truncated or not an FMU/SSP)") from None
    except OSError as error:
        raise FmuError(f"{archive}: cannot read: {error.strerror or error}") from None
    return folder
