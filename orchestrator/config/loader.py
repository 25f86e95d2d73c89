"""Reading config files: YAML, ``extends``/``include`` merging, ``--set`` overrides, and the
file each key came from (for the one-line messages of :mod:`orchestrator.config.checks`)."""

from __future__ import annotations

import copy
from pathlib import Path

from ..errors import ConfigError, ValidationError
from ..problems import close
from .parameters import normalize, override_path
from .yaml_text import parse_value, read_yaml

#: The top-level keys the core understands; a caller adds its own sections (config.load).
CORE_KEYS = (
    "extends", "include", "experiment", "parameters", "components", "connections", "record",
    "events",
)  # fmt: skip


class Origins:
    """Which file set each key path (for messages)."""

    def __init__(self):
        self.files: dict[tuple, str] = {}
        self.shown: dict[tuple, tuple] = {}  # connections.i -> (file, path as written)

    def mark(self, data, where: str, prefix: tuple = ()) -> None:
        self.files[prefix] = where
        if isinstance(data, dict):
            for key, value in data.items():
                self.mark(value, where, (*prefix, str(key)))
        elif isinstance(data, list):
            for i, value in enumerate(data):
                self.mark(value, where, (*prefix, str(i)))

    def of(self, path: tuple) -> str:
        path = tuple(path)
        for prefix in _prefixes(path):
            if prefix in self.shown:  # an entry a connection edit added or moved
                where, original = self.shown[prefix]
                if where is not None:
                    return where
                path = (*original, *path[len(prefix) :])
                break
        while path and path not in self.files:
            path = path[:-1]
        return self.files.get(path, "<config>")

    def display(self, path: tuple) -> tuple:
        """The key path as its file wrote it (``connections.add.2`` for the third addition
        of a part, not its place in the merged list)."""
        path = tuple(path)
        for prefix in _prefixes(path):
            if prefix in self.shown:
                return (*self.shown[prefix][1], *path[len(prefix) :])
        return path

    def note_connections(self, data: dict) -> None:
        """Remember where each entry of an edited connection list came from."""
        entries = data.get("connections")
        for i, source in enumerate(getattr(entries, "sources", ())):
            self.shown[("connections", str(i))] = source


def _prefixes(path: tuple):
    return (path[:n] for n in range(len(path), 0, -1))


class Connections(list):
    """A connection list made by an edit: ``sources[i]`` is ``(file or None, key path)`` of
    entry ``i`` as written (None: the file that set that key path)."""

    sources: list = []


class PendingEdit(dict):
    """A connection edit (``{add, remove}``) that has no list to edit yet; ``where``: its
    file."""

    where: str = ""


def merge(base: dict, over: dict, where: str = "") -> dict:
    """Deep merge: mappings merge key by key, anything else in ``over`` replaces; a
    ``connections`` mapping (``{add: [...], remove: [...]}``) edits the base's list
    (:func:`edit_connections`). ``where``: the file of ``over`` (for messages)."""
    out = dict(base)
    for key, value in over.items():
        edit = isinstance(value, dict) and set(value) <= set(EDIT_KEYS)
        if key == "connections" and edit and out.get(key) is None:
            # a part's edit with no base yet (``extends: [base.yaml, wind.yaml]`` loads
            # wind.yaml alone first): kept, to edit the base's list it is merged onto;
            # resolve_connections applies what is left at the end
            pending = PendingEdit(copy.deepcopy(value))
            pending.where = getattr(value, "where", "") or where
            out[key] = pending
        elif key == "connections" and isinstance(out.get(key), PendingEdit) and not edit:
            part = out[key].where
            raise ConfigError(
                f"{part}: connections: an edit ({{add, remove}}) of a part listed before the "
                f"config it edits ({where or 'the next file'} sets the connections after it): "
                f"list {Path(part).name} last in extends (extends: [base.yaml, "
                f"{Path(part).name}])"
            )
        elif (
            key == "connections"
            and isinstance(value, dict)
            and (isinstance(out.get(key), list) or edit)
        ):
            if isinstance(out.get(key), dict):
                raise ConfigError(
                    f"{getattr(value, 'where', '') or where}: connections: two edits ({{add, "
                    "remove}) with no list of connections under them: extend a config that "
                    "has one"
                )
            out[key] = edit_connections(out.get(key), value, getattr(value, "where", "") or where)
        elif isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge(out[key], value, where)
        else:
            out[key] = copy.deepcopy(value)
    return out


EDIT_KEYS = ("add", "remove")


def _ends(entry) -> tuple[str, str] | None:
    """``(source, target)`` text of a connection entry (``'a.x -> b.y'`` or a mapping)."""
    if isinstance(entry, str) and "->" in entry:
        src, _, dst = entry.partition("->")
        return src.strip(), dst.strip()
    if isinstance(entry, dict) and isinstance(entry.get("from"), str):
        return entry["from"].strip(), str(entry.get("to", "")).strip()
    return None


def resolve_connections(data: dict, where: str = "") -> dict:
    """``data`` with a connection edit that found no base applied to an empty list."""
    edit = data.get("connections")
    if isinstance(edit, dict) and set(edit) <= set(EDIT_KEYS):
        data["connections"] = edit_connections(None, edit, getattr(edit, "where", "") or where)
    return data


def edit_connections(base, edit: dict, where: str = "") -> list:
    """The base's connections with ``edit["remove"]`` taken out and ``edit["add"]`` appended.

    A ``remove`` entry is ``'a.out -> b.in'`` (that connection) or ``'b.in'`` (whatever feeds
    that input); both sides may be glob patterns (``'wind.* -> uav.*'``, ``'uav.fd?'``). An
    entry that matches no connection is an error, so that a typo is never silent."""
    import fnmatch

    at = f"{where}: " if where else ""
    for key in edit:
        if key not in EDIT_KEYS:
            raise ConfigError(
                f"{at}connections.{key}: unknown key{close(key, EDIT_KEYS)} (expected add and/or "
                "remove, or a list that replaces the connections)"
            )
    entries = list(base) if isinstance(base, list) else []
    sources = getattr(base, "sources", None) or [
        (None, ("connections", str(i))) for i in range(len(entries))
    ]
    kept = list(zip(entries, sources))
    removals = edit.get("remove") or []
    additions = edit.get("add") or []
    if not isinstance(removals, list) or not isinstance(additions, list):
        raise ConfigError(f"{at}connections: add and remove expect lists of connections")
    for pattern in removals:
        if not isinstance(pattern, str) or not pattern.strip():
            raise ConfigError(f"{at}connections.remove: expected 'a.out -> b.in' or 'b.in', got "
                              f"{pattern!r}")  # fmt: skip
        src, arrow, dst = pattern.partition("->")
        src, dst = (src.strip(), dst.strip()) if arrow else ("*", src.strip())

        def matches(entry, src=src, dst=dst):
            ends = _ends(entry)
            return (
                ends is not None
                and fnmatch.fnmatchcase(ends[0], src)
                and (fnmatch.fnmatchcase(ends[1], dst))
            )

        if not any(matches(e) for e, _ in kept):
            raise ConfigError(f"{at}connections.remove: {pattern!r} matches no connection of the "
                              "base config")  # fmt: skip
        kept = [(e, source) for e, source in kept if not matches(e)]
    out = Connections(e for e, _ in kept)
    out.sources = [source for _, source in kept]
    for k, entry in enumerate(additions):
        out.append(copy.deepcopy(entry))
        out.sources.append((where or None, ("connections", "add", str(k))))
    return out


def absolute_fmus(data: dict, folder: Path) -> None:
    """Make FMU paths (not project model names) relative to the file that names them."""
    components = data.get("components")
    if not isinstance(components, dict):
        return  # reported by the checks
    for spec in components.values():
        if isinstance(spec, dict) and isinstance(spec.get("fmu"), str):
            fmu = spec["fmu"]
            if ("/" in fmu or fmu.endswith(".fmu")) and not Path(fmu).is_absolute():
                spec["fmu"] = str((folder / fmu).resolve())


def parent_files(parents, where, key: str) -> list[str]:
    """The file names under ``extends``/``include``: one string or a list of strings."""
    names = [parents] if isinstance(parents, str) else parents
    if not isinstance(names, list) or not all(isinstance(n, str) and n for n in names):
        raise ConfigError(f"{where}: {key}: expected a file name or a list of file names")
    return names


def load_file(path: Path, origins: Origins, seen: tuple = ()) -> dict:
    path = path.resolve() if path.exists() else path
    if path in seen:
        raise ConfigError(f"{path}: extends itself (through {' -> '.join(map(str, seen))})")
    data = normalize(read_yaml(path))
    absolute_fmus(data, path.parent)
    merged: dict = {}
    for key in ("extends", "include"):
        parents = data.pop(key, None)
        if parents is None:
            continue
        for parent in parent_files(parents, path, key):
            parent_path = path.parent / str(parent)
            loaded = load_file(parent_path, origins, (*seen, path))
            merged = merge(merged, loaded, str(parent_path.resolve()))
    origins.mark(data, str(path))
    return merge(merged, data, str(path))


def apply_overrides(data: dict, overrides, origins: Origins, top_keys=CORE_KEYS) -> dict:
    """``comp.var=value`` sets a component's parameter or start value; ``experiment.stop=5``
    (or any other top-level dotted path) sets that key; ``parameters.NAME=value`` the value
    of the system parameter NAME. ``overrides`` is a list of strings or a mapping of dotted
    keys to values."""
    items = overrides.items() if isinstance(overrides, dict) else None
    if items is None:
        items = []
        for text in overrides or ():
            key, sep, value = str(text).partition("=")
            if not sep or "." not in key:
                raise ConfigError(f"--set {text}: expected comp.var=value")
            items.append((key.strip(), parse_value(value.strip())))
    data = copy.deepcopy(data)
    for key, value in items:
        head, _, rest = key.partition(".")
        if head == "parameters":
            path = override_path(key, data)
        elif head in top_keys:
            path = [head, *rest.split(".")]
        else:
            known = data.get("components") or {}
            if head not in known:
                raise ValidationError(
                    [f"--set: {key}: unknown component {head!r}{close(head, known)}"]
                )
            path = ["components", head, "set", rest]  # classified later by causality
        if any(not part for part in path):
            raise ConfigError(f"--set {key}: expected a dotted path without empty parts")
        node = data
        for i, part in enumerate(path[:-1]):
            child = node.setdefault(part, {})
            if not isinstance(child, dict):
                where = ".".join(path[: i + 1])
                kind = "a list" if isinstance(child, list) else f"a {type(child).__name__}"
                hint = (
                    " (use connections: {add, remove} in a config)" if head == "connections" else ""
                )
                raise ConfigError(
                    f"--set {key}: {where} is {kind}, not a mapping: nothing to set there{hint}"
                )
            node = child
        node[path[-1]] = value
        origins.files[tuple(path)] = "--set"
    return data
