"""Reading YAML files and values as YAML 1.2 reads them: a regular UTF-8 file of bounded
size, a top-level mapping, no repeated key, no recursive alias and no alias bomb (the one-line
messages of :mod:`orchestrator.config.checks`)."""

from __future__ import annotations

from pathlib import Path

import yaml

from ..errors import ConfigError

MAX_NODES = 1_000_000  # values in a config after expanding YAML aliases


def check_tree(data, where: str) -> None:
    """Refuse a YAML document that contains itself (``&a [*a]``) or that expands to more
    than :data:`MAX_NODES` values through aliases (the "billion laughs"): the merge, the
    origins and the checks walk the expanded tree."""
    count = 0
    stack = [(data, ())]
    while stack:
        node, parents = stack.pop()
        count += 1
        if count > MAX_NODES:
            raise ConfigError(
                f"{where}: too large: more than {MAX_NODES} values once YAML aliases are expanded"
            )
        if isinstance(node, dict | list):
            if id(node) in parents:
                raise ConfigError(f"{where}: recursive YAML alias (a node that contains itself)")
            inner = (*parents, id(node))
            children = node.values() if isinstance(node, dict) else node
            stack.extend((child, inner) for child in children)


#: The largest config file read [bytes]: a config is text of a few kilobytes; a device, a
#: FIFO or a huge file is refused before it is read.
MAX_CONFIG_BYTES = 8 << 20


class _UniqueKeyLoader(yaml.SafeLoader):
    """PyYAML's safe loader, refusing a mapping that repeats a key (the last one would win
    without a word)."""

    def construct_mapping(self, node, deep=False):
        seen = {}
        for key_node, _value_node in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                first = seen.setdefault(key, key_node)
            except TypeError:  # an unhashable key: PyYAML reports it below
                continue
            if first is not key_node:
                line = first.start_mark.line + 1
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {key!r} (first at line {line})", key_node.start_mark
                )
        return super().construct_mapping(node, deep)


_UniqueKeyLoader.add_constructor(
    yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _UniqueKeyLoader.construct_mapping
)


def _yaml12_resolvers(loader) -> None:
    """Plain scalars as YAML 1.2's core schema reads them (PyYAML implements YAML 1.1):
    ``7e-1``, ``1e308`` and ``1.0e12`` are numbers, ``0777`` is 777 (``0o777`` is octal),
    ``1_000``, ``1:30`` and ``2024-01-01`` are text, only ``true``/``false`` are Booleans
    (``yes``, ``on`` are text) and only ``null``, ``~`` and nothing are null."""
    import re

    loader.yaml_implicit_resolvers = {}
    rules = (
        ("tag:yaml.org,2002:bool", r"true|True|TRUE|false|False|FALSE", "tTfF"),
        ("tag:yaml.org,2002:int", r"[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+", "-+0123456789"),
        (
            "tag:yaml.org,2002:float",
            r"[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
            r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN)",
            "-+0123456789.",
        ),
        ("tag:yaml.org,2002:null", r"~|null|Null|NULL|", ["~", "n", "N", ""]),
        ("tag:yaml.org,2002:merge", r"<<", "<"),
    )
    for tag, pattern, first in rules:
        loader.add_implicit_resolver(tag, re.compile(rf"^(?:{pattern})$"), list(first))

    def integer(self, node):
        text = self.construct_scalar(node)
        sign, digits = (-1, text[1:]) if text[0] == "-" else (1, text.lstrip("+"))
        if digits.startswith(("0o", "0x")):
            return sign * int(digits[2:], 8 if digits[1] == "o" else 16)
        return sign * int(digits, 10)

    def real(self, node):
        text = self.construct_scalar(node).lower()
        if text.endswith((".inf", ".nan")):
            return float(text.replace(".", ""))
        return float(text)

    loader.add_constructor("tag:yaml.org,2002:int", integer)
    loader.add_constructor("tag:yaml.org,2002:float", real)


_yaml12_resolvers(_UniqueKeyLoader)


def read_text(path: Path, what: str = "a YAML config") -> str:
    """The UTF-8 text of a regular file of at most :data:`MAX_CONFIG_BYTES`."""
    import stat

    try:
        info = path.stat()
    except OSError as error:
        raise ConfigError(f"{path}: cannot read: {error.strerror or error}") from None
    if stat.S_ISDIR(info.st_mode):
        raise ConfigError(f"{path}: a folder, expected {what} (a file)")
    if not stat.S_ISREG(info.st_mode):
        raise ConfigError(f"{path}: not a regular file (a device or a pipe), expected {what}")
    if info.st_size > MAX_CONFIG_BYTES:
        raise ConfigError(
            f"{path}: {info.st_size} bytes, expected {what} of at most {MAX_CONFIG_BYTES} bytes"
        )
    try:
        with open(path, "rb") as handle:
            raw = handle.read(MAX_CONFIG_BYTES + 1)
        return raw.decode("utf-8")
    except OSError as error:
        raise ConfigError(f"{path}: cannot read: {error.strerror or error}") from None
    except UnicodeDecodeError as error:
        raise ConfigError(f"{path}: not UTF-8 text (byte {error.start}): expected {what}") from None


def yaml_value(text: str):
    """Parse YAML ``text`` with the safe loader that refuses repeated keys."""
    return yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 - a SafeLoader subclass


def read_yaml(path: Path, what: str = "a YAML config (experiment, components, ...)") -> dict:
    """A YAML file whose top level is a mapping (one-line ConfigError otherwise; ``what``:
    what an empty file was expected to be)."""
    text = read_text(Path(path))
    try:
        data = yaml_value(text)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        problem = getattr(error, "problem", None) or (str(error).splitlines() or ["?"])[0]
        kind = (
            "YAML error"
            if isinstance(error, yaml.constructor.ConstructorError)
            else ("YAML syntax error")
        )
        raise ConfigError(f"{path}: {where}{kind}: {problem}") from None
    except RecursionError:
        raise ConfigError(f"{path}: YAML nested too deeply") from None
    if data is None:
        raise ConfigError(f"{path}: empty: expected {what}")
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping at the top level")
    check_tree(data, str(path))
    return data



def parse_value(text: str):
    """A ``--set`` value: YAML scalar syntax (``0.7``, ``true``, ``3``, ``[1, 2]``)."""
    try:
        value = yaml_value(text)
    except yaml.YAMLError:
        return text
    check_tree(value, f"--set value {text[:40]!r}")
    return value
