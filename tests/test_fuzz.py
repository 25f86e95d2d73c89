"""Property-based fuzzing (hypothesis) of the config loader and the SSP reader: any input
gives a valid system or a ConfigError (one line per problem), never another exception."""

from __future__ import annotations

import copy
import zipfile
from pathlib import Path

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from orchestrator.config.checks import COMPONENT_KEYS, EXPERIMENT_KEYS
from orchestrator.config.loader import CORE_KEYS
from orchestrator.config.wiring import EVENT_KEYS
from orchestrator.errors import ConfigError
from orchestrator.ssp import reader as ssp  # a broken SSP reader fails here, never skips
from orchestrator.structure import System
from quadtrack import load

BAD = Path(__file__).resolve().parent / "data" / "bad"
FAST = settings(
    max_examples=60,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)

WORDS = [
    *CORE_KEYS, "mission", *EXPERIMENT_KEYS, *COMPONENT_KEYS, *EVENT_KEYS, "variables",
    "interval", "from",
    "to", "factor", "offset", "target", "camera", "GroundTarget", "Camera", "target.xt",
    "camera.xt", "target.xt -> camera.xt", "camera.*", "speed", "x", "gauss-seidel", "jacobi",
    "roles", "figures", "uav", "fmu_truncated.fmu", "a/b.fmu", "",
]  # fmt: skip
scalars = (
    st.none()
    | st.booleans()
    | st.integers(-(10**12), 10**12)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.sampled_from(WORDS)
    | st.text(max_size=12)
)
keys = st.sampled_from(WORDS) | st.text(max_size=8) | st.integers(-3, 3)
trees = st.recursive(
    scalars,
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(keys, inner, max_size=5),
    max_leaves=30,
)

VALID = {
    "experiment": {"stop": 1.0, "step": 0.001, "seed": 3},
    "components": {
        "target": {"fmu": "GroundTarget", "parameters": {"speed": 1.0}},
        "camera": {"fmu": "Camera", "multiple": 2},
    },
    "connections": [
        "target.xt -> camera.xt",
        {"from": "target.yt", "to": "camera.yt", "factor": 1.0, "offset": 0.5},
    ],
    "record": {"variables": ["camera.u?", "target.*"], "interval": 0.01},
    "events": [{"at": 0.5, "until": 0.6, "set": {"camera.x": 1.0}}],
}


def outcome(config) -> None:
    try:
        system = load(config)
    except ConfigError as error:
        assert str(error).strip(), "an empty message"
        for line in str(error).splitlines():
            assert line.strip()
        return
    assert isinstance(system, System)


def test_the_valid_base_loads():
    assert isinstance(load(VALID), System)


@FAST
@given(trees)
def test_random_structures(data):
    outcome(data if isinstance(data, dict) else {"experiment": data})


@FAST
@given(st.dictionaries(st.sampled_from(CORE_KEYS[2:]), trees, max_size=6))
def test_random_top_level_sections(data):
    outcome(data)


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _paths(value, (*prefix, key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _paths(value, (*prefix, i))


PATHS = [p for p in _paths(VALID) if p]


@st.composite
def mutated(draw):
    data = copy.deepcopy(VALID)
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(PATHS))
        node = data
        try:
            for part in path[:-1]:
                node = node[part]
            action = draw(st.sampled_from(["replace", "delete", "duplicate"]))
            if action == "replace":
                node[path[-1]] = draw(trees)
            elif action == "delete":
                del node[path[-1]]
            elif isinstance(node, list):
                node.append(copy.deepcopy(node[path[-1]]))
            else:
                node[draw(keys)] = copy.deepcopy(node[path[-1]])
        except (KeyError, IndexError, TypeError):
            pass  # an earlier mutation removed or replaced the path
    return data


@FAST
@given(mutated())
def test_mutated_valid_configs(data):
    outcome(data)


@FAST
@given(st.text(max_size=200) | st.binary(max_size=200).map(lambda b: b.decode("latin-1")))
def test_random_yaml_text(tmp_path_factory, text):
    path = tmp_path_factory.mktemp("fuzz") / "config.yaml"
    path.write_text(yaml.safe_dump(VALID) + text if len(text) % 2 else text, encoding="utf-8")
    outcome(path)


@FAST
@given(mutated())
def test_mutated_configs_as_files(tmp_path_factory, data):
    path = tmp_path_factory.mktemp("fuzz") / "config.yaml"
    path.write_text(yaml.safe_dump(data))
    outcome(path)


# -- the SSP reader -------------------------------------------------------------------------

with zipfile.ZipFile(BAD / "ssp_dangling_element.ssp") as _archive:
    SSD = _archive.read("SystemStructure.ssd").decode()
    INNER = _archive.read("resources/a.fmu")
SSD_OK = SSD.replace('endElement="ghost"', 'endElement="b"')


@st.composite
def ssd_texts(draw):
    text = SSD_OK
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["cut", "insert", "replace-attribute", "delete"]))
        at = draw(st.integers(0, len(text)))
        if kind == "cut":
            text = text[:at]
        elif kind == "insert":
            text = text[:at] + draw(st.sampled_from(["<", ">", '"', "&", "<x/>", "\x00"])
                                    | st.text(max_size=5)) + text[at:]  # fmt: skip
        elif kind == "delete":
            text = text[:at] + text[at + draw(st.integers(1, 40)) :]
        else:
            name = draw(st.sampled_from(["name", "source", "kind", "startElement",
                                         "endConnector", "stopTime", "type"]))  # fmt: skip
            odd = ["", "ghost", "-1", "nan", "../x.fmu", "/etc/passwd", "resources/a.fmu", "1e400"]
            value = draw(st.sampled_from(odd) | st.text(max_size=6))
            text = text.replace(f'{name}="', f'{name}="{value}', 1)
    return text


@FAST
@given(ssd_texts())
def test_mutated_ssp_archives(tmp_path_factory, text):
    path = tmp_path_factory.mktemp("fuzz") / "system.ssp"
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr("SystemStructure.ssd", text.encode("utf-8", "surrogatepass"))
        archive.writestr("resources/a.fmu", INNER)
    try:
        config = ssp.read_ssp(path)
    except ConfigError as error:
        assert str(error).strip()
        return
    outcome(config)
