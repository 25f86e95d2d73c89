"""FMU and SSP archives: safe extraction, once per process, and the checked model description.

Archives come from anywhere. An entry with an absolute path, a ``..`` component, a drive
letter or a symbolic link is rejected before anything is written, so that an archive can never
write outside its folder.

Every archive (an FMU, an SSP, the FMUs inside an SSP) is extracted once per process and
content into one temporary folder (``cosim_archives_*``, removed at exit), keyed by the
SHA-256 of its bytes. A pythonfmu shared library must stay loaded for the life of the process
and must not be loaded from two folders (it crashes or fails to instantiate): the same FMU
always comes back in the same folder.
"""

from __future__ import annotations

import atexit
import hashlib
import shutil
import stat
import tempfile
import threading
import xml.etree.ElementTree as ElementTree
import zipfile
import zlib
from pathlib import Path, PurePosixPath

from fmpy import platform as fmpy_platform
from fmpy import platform_tuple, read_model_description, sharedLibraryExtension

from ..errors import FmuError, one_line

_lock = threading.Lock()
_root: Path | None = None
_folders: dict[str, Path] = {}  # content hash -> extraction folder
_sources: dict[Path, Path] = {}  # extraction folder -> the archive it came from
_descriptions: dict[str, object] = {}  # content hash -> checked model description


def file_hash(path: str | Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


# -- safe extraction --------------------------------------------------------------------------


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


#: The most an archive may unpack to [bytes], and its most entries (a zip bomb is refused).
MAX_EXTRACTED = 4 << 30
MAX_ENTRIES = 100_000
COMPRESSIONS = (zipfile.ZIP_STORED, zipfile.ZIP_DEFLATED, zipfile.ZIP_BZIP2, zipfile.ZIP_LZMA)


def safe_extract(archive: str | Path, folder: str | Path) -> Path:
    """Extract ``archive`` into ``folder`` after checking every entry; return the folder."""
    archive, folder = Path(archive), Path(folder)
    try:
        with zipfile.ZipFile(archive) as zf:
            members = zf.infolist()
            for info in members:
                check_member(archive, info)
                if info.flag_bits & 0x1:
                    raise FmuError(f"{archive}: archive entry {info.filename!r} is encrypted")
                if info.compress_type not in COMPRESSIONS:
                    method = info.compress_type
                    raise FmuError(f"{archive}: archive entry {info.filename!r} uses an "
                                   f"unsupported compression (method {method})")  # fmt: skip
            total = sum(info.file_size for info in members)
            if total > MAX_EXTRACTED or len(members) > MAX_ENTRIES:
                raise FmuError(f"{archive}: unpacks to {total} bytes in {len(members)} entries, "
                               f"more than the {MAX_EXTRACTED} bytes and {MAX_ENTRIES} entries "
                               "allowed (a zip bomb?)")  # fmt: skip
            folder.mkdir(parents=True, exist_ok=True)
            root = folder.resolve()
            for info in members:
                target = (folder / info.filename).resolve()
                if root != target and root not in target.parents:
                    raise FmuError(f"{archive}: unsafe archive entry {info.filename!r}")
            zf.extractall(folder)
    except zipfile.BadZipFile as error:
        raise FmuError(f"{archive}: not a zip archive or a damaged one ({error})") from None
    except (RuntimeError, NotImplementedError, EOFError, zlib.error) as error:
        raise FmuError(f"{archive}: cannot extract: {one_line(error)}") from None
    except OSError as error:
        raise FmuError(f"{archive}: cannot read: {error.strerror or error}") from None
    return folder


def remove_all() -> None:
    """Delete the extraction folder of every archive (run at exit; also by
    :func:`orchestrator.engine.signals.end_process`, which ends a process without exit
    handlers)."""
    if _root is not None:
        shutil.rmtree(_root, ignore_errors=True)


def extracted(archive: str | Path) -> Path:
    """The folder ``archive`` is extracted into: once per process and content."""
    global _root
    path = Path(archive)
    if path.is_dir():
        raise FmuError(f"{path}: a folder, expected an archive file")
    if not path.is_file():
        raise FmuError(f"{path}: no such file")
    try:
        key = file_hash(path)
    except OSError as error:
        raise FmuError(f"{path}: cannot read: {error.strerror or error}") from None
    with _lock:
        if key in _folders:
            return _folders[key]
        if _root is None:
            _root = Path(tempfile.mkdtemp(prefix="cosim_archives_"))
            atexit.register(remove_all)
        folder = safe_extract(path, _root / key[:16])
        _folders[key] = folder
        _sources[folder] = path
        return folder


def origin(path: str | Path) -> tuple[Path, str] | None:
    """``(archive, member)`` if ``path`` lies in an extraction folder (an FMU inside an SSP),
    else None: the temporary folder means nothing once the process has ended."""
    path = Path(path)
    with _lock:
        sources = dict(_sources)
    for folder, archive in sources.items():
        if folder in path.parents:
            return archive, path.relative_to(folder).as_posix()
    return None


def remove_extracted(archive: str | Path) -> None:
    """Forget and delete the extraction of ``archive`` (an archive found to be unusable)."""
    key = file_hash(archive)
    with _lock:
        folder = _folders.pop(key, None)
        _descriptions.pop(key, None)
    if folder is not None:
        shutil.rmtree(folder, ignore_errors=True)


# -- FMUs ----------------------------------------------------------------------------------------


def unpacked(fmu: str | Path):
    """``(folder, model_description)`` of ``fmu``, extracted once per process and content.

    Raises :class:`FmuError` (one line, naming the file) for anything that is not a readable
    FMI 2.0 or 3.0 co-simulation FMU with a binary for this platform.
    """
    path = Path(fmu)
    if not path.is_file() and not path.is_dir():
        raise FmuError(f"{path}: no such FMU file")
    folder = extracted(path)
    key = file_hash(path)
    with _lock:
        description = _descriptions.get(key)
    if description is None:
        try:
            description = _read_description(path, folder)
        except FmuError:
            remove_extracted(path)
            raise
        with _lock:
            _descriptions[key] = description
    return folder, description


def _read_description(path: Path, folder: Path):
    """The checked model description of the FMU ``path`` extracted into ``folder``."""
    xml = folder / "modelDescription.xml"
    if not xml.is_file():
        raise FmuError(f"{path}: no modelDescription.xml in the archive (not an FMU)")
    version = _fmi_version(xml)
    if version is not None and not _supported(version):
        raise FmuError(f"{path}: FMI version {version}, expected {EXPECTED}")
    try:
        description = read_model_description(str(xml))
    except Exception as error:  # fmpy raises plain exceptions for bad XML
        problems = getattr(error, "problems", None)  # fmpy's ValidationError
        detail = problems[0] if problems else (str(error).splitlines() or [repr(error)])[0]
        raise FmuError(f"{path}: invalid modelDescription.xml: {one_line(detail)}") from None
    if not _supported(description.fmiVersion):
        raise FmuError(f"{path}: FMI version {description.fmiVersion}, expected {EXPECTED}")
    if description.coSimulation is None:
        raise FmuError(f"{path}: not a co-simulation FMU (expected FMI {EXPECTED} co-simulation)")
    _check_references(path, description)
    _refuse_arrays(path, description)
    identifier = description.coSimulation.modelIdentifier
    platform = platform_tuple if description.fmiVersion.startswith("3") else fmpy_platform
    binary = folder / "binaries" / platform / (identifier + sharedLibraryExtension)
    if not binary.is_file():
        raise FmuError(
            f"{path}: no binary for this platform (expected binaries/{platform}/"
            f"{identifier}{sharedLibraryExtension} in the archive)"
        )
    return description


#: The FMI versions the master runs.
EXPECTED = "2.0 or 3.0"


def _supported(version: str) -> bool:
    """FMI 2.0, and 3.0 with its minor releases (3.0.1, 3.0.2)."""
    return version == "2.0" or version == "3.0" or version.startswith("3.0.")


def _fmi_version(xml: Path) -> str | None:
    """The ``fmiVersion`` attribute of the root element, or None if unreadable."""
    try:
        for _event, element in ElementTree.iterparse(str(xml), events=("start",)):
            return element.get("fmiVersion")
    except ElementTree.ParseError:
        return None
    return None


def _refuse_arrays(path: Path, description) -> None:
    """FMI 3.0 array variables (``<Dimension>``) are refused: the master gets, sets,
    connects and records one value per variable (an array's values would be read as its
    first one, and the FMU refuses a get of fewer values than its size)."""
    arrays = [v.name for v in description.modelVariables if getattr(v, "dimensions", None)]
    if arrays:
        shown = ", ".join(arrays[:5]) + (f" and {len(arrays) - 5} more" if len(arrays) > 5 else "")
        raise FmuError(f"{path}: array variables {shown} (FMI 3.0 <Dimension>): the master "
                       "runs FMUs of scalar variables only")  # fmt: skip


def _check_references(path: Path, description) -> None:
    """Two variables of one type may share a value reference only as aliases of each other:
    never when one of them can be set (an input or a parameter), which would silently change
    the other."""
    seen: dict[tuple[str, int], object] = {}
    for v in description.modelVariables:
        key = (v.type, v.valueReference)
        other = seen.setdefault(key, v)
        if other is not v and {"input", "parameter"} & {v.causality, other.causality}:
            raise FmuError(
                f"{path}: invalid modelDescription.xml: value reference {v.valueReference} "
                f"({v.type}) is shared by {other.name} ({other.causality}) and {v.name} "
                f"({v.causality})"
            )
