"""Every physical fact stated once: the target's half side and the camera mount are
each written as a number once in the source, in ``estimators/geometry.py``, and every
parameter, table and default that carries one takes it from there.

Two guards: an AST scan of the packages for the fact's number in the fact's role (a numeric
literal whose context, the name it is assigned or passed to, the variable it is the start
value of, the argument it is the default of, names the fact), which must find exactly the one
definition; and the defaults themselves, in the pure classes and in the built FMUs' model
descriptions (what a tool reads through FMI), compared with the constants.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest
from fmpy import read_model_description

from estimators.geometry import CAMERA_MOUNT, TARGET_HALF_SIDE, TARGET_VERTEX_SIGNS

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("fmus", "estimators", "quadtrack", "orchestrator")
#: fact -> (its numbers, the names of its roles)
FACTS = {
    "target half side": ({0.2}, re.compile(r"half|side|size|vert", re.I)),
    "camera mount": ({0.05}, re.compile(r"cam|mount|offset", re.I)),
}
#: where each fact is stated: file, the name it is bound to
DEFINITIONS = {
    ("estimators/geometry.py", "TARGET_HALF_SIDE", "target half side"),
    ("estimators/geometry.py", "CAMERA_MOUNT", "camera mount"),
}


def _names(node) -> list[str]:
    """The names a target or an operand stands for (``x``, ``self.x``, ``a, b``)."""
    if isinstance(node, ast.Name):
        return [node.id]
    if isinstance(node, ast.Attribute):
        return [node.attr]
    if isinstance(node, ast.Subscript):
        return _names(node.value)
    if isinstance(node, ast.Tuple | ast.List):
        return [n for element in node.elts for n in _names(element)]
    return []


def _roles(node, parents: dict) -> list[str]:
    """The names in the context of the literal ``node``, from it up to its statement: the
    keyword it is passed as, the argument it is the default of, the key it is the value of,
    the first string argument of the call it is in (``Var("half_size", PARAMETER, 0.2)``),
    the other operands of the expression, and what the statement assigns (pairing a tuple of
    values with a tuple of targets element by element)."""
    roles: list[str] = []
    child, parent = node, parents.get(node)
    while parent is not None:
        if isinstance(parent, ast.keyword) and parent.arg:
            roles.append(parent.arg)
        elif isinstance(parent, ast.arguments):
            positional = [*parent.posonlyargs, *parent.args]
            pairs = list(zip(positional[len(positional) - len(parent.defaults):],
                             parent.defaults))  # fmt: skip
            pairs += [(a, d) for a, d in zip(parent.kwonlyargs, parent.kw_defaults) if d]
            roles += [a.arg for a, d in pairs if d is child]
        elif isinstance(parent, ast.Dict):
            roles += [k.value for k, v in zip(parent.keys, parent.values)
                      if v is child and isinstance(k, ast.Constant) and isinstance(k.value, str)]
        elif isinstance(parent, ast.Call):
            first = parent.args[0] if parent.args else None
            if isinstance(first, ast.Constant) and isinstance(first.value, str):
                roles.append(first.value)
        elif isinstance(parent, ast.BinOp | ast.Compare | ast.BoolOp | ast.IfExp):
            operands = [n for n in ast.iter_child_nodes(parent) if n is not child]
            roles += [name for n in operands for part in ast.walk(n) for name in _names(part)]
        elif isinstance(parent, ast.Assign | ast.AnnAssign | ast.AugAssign):
            targets = parent.targets if isinstance(parent, ast.Assign) else [parent.target]
            for target in targets:
                paired = (
                    isinstance(target, ast.Tuple)
                    and isinstance(child, ast.Tuple)
                    and len(target.elts) == len(child.elts)
                )
                if paired:
                    index = next(i for i, e in enumerate(child.elts) if _contains(e, node))
                    roles += _names(target.elts[index])
                else:
                    roles += _names(target)
            break
        elif isinstance(parent, ast.Return):
            function = parent
            while function is not None and not isinstance(function, ast.FunctionDef):
                function = parents.get(function)
            roles += [function.name] if function is not None else []
            break
        elif isinstance(parent, ast.stmt):
            break
        child, parent = parent, parents.get(parent)
    return roles


def _contains(tree, node) -> bool:
    return any(n is node for n in ast.walk(tree))


def _number(node) -> float | None:
    if isinstance(node, ast.Constant) and type(node.value) in (int, float):
        return abs(float(node.value))
    return None


def copies_in(source: str) -> list[tuple[int, str, str]]:
    """``(line, fact, role names)`` of every number of a fact written in one of its roles."""
    tree = ast.parse(source)
    parents = {child: parent for parent in ast.walk(tree) for child in ast.iter_child_nodes(parent)}
    found = []
    for node in ast.walk(tree):
        value = _number(node)
        if value is None:
            continue
        for fact, (values, role) in FACTS.items():
            if value in values:
                names = [n for n in _roles(node, parents) if role.search(n)]
                if names:
                    found.append((node.lineno, fact, ",".join(names)))
    return found


def scan() -> set[tuple[str, str, str]]:
    """``(file, role names, fact)`` of every copy of a fact in the packages."""
    out = set()
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            rel = path.relative_to(ROOT).as_posix()
            for _line, fact, names in copies_in(path.read_text()):
                out.add((rel, names, fact))
    return out


def test_each_fact_is_written_as_a_number_once_in_the_source():
    assert scan() == DEFINITIONS


@pytest.mark.parametrize(
    "copy",
    [
        'Var("half_size", PARAMETER, 0.2, "half side of the square target", "m")',
        "half_size: float = parameter(0.2, 'target half side', 'm')",
        "def camera_pose(x, offset=(0.0, 0.0, -0.05)):\n    pass",
        "def f(*, half_size=0.2):\n    pass",
        "cam_z = -0.05",
        "other, half_side = 1.0, 0.2",
        "self._sensor = scene_of(params, start, half_size=0.2)",
        "D = 2.0 * 0.2 if self.half_size is None else 2.0 * self.half_size",
        "values = {'cam_offset': 0.05}",
        "def default_mount():\n    return (0.0, 0.0, -0.05)",
    ],
)
def test_the_scan_finds_a_copy_put_back(copy):
    """The guard can fail: each way a copy came back is found."""
    assert copies_in(copy), copy


@pytest.mark.parametrize(
    "other",
    [
        'Var("confirm_time", PARAMETER, 0.2, "detection must hold this long", "s")',
        "sig_size, sig_sides, sig_angle = 0.12, 0.05, 4.0",
        "trim = min(1.5, 0.2 * length)",
        'Var("kf_jerk_psd", PARAMETER, 0.05, "jerk", "m2/s5")',
        "h = half_size * rng.uniform(0.4, 0.55)",
    ],
)
def test_the_same_numbers_in_other_roles_are_not_copies(other):
    assert not copies_in(other), other


# -- the defaults that carry a fact --------------------------------------------------------------

#: FMU -> {parameter: the constant it carries}
CARRIERS = {
    "GroundTarget": {"half_size": TARGET_HALF_SIDE},
    "Camera": {"half_size": TARGET_HALF_SIDE, "cam_x": CAMERA_MOUNT[0], "cam_y": CAMERA_MOUNT[1],
               "cam_z": CAMERA_MOUNT[2]},
    "VisionEstimator": {"half_size": TARGET_HALF_SIDE, "cam_offset": -CAMERA_MOUNT[2]},
    # the footprint from the estimated attitude and the altimeter (fmus/parts/coverage.py)
    "MissionGuidance": {"cam_x": CAMERA_MOUNT[0], "cam_y": CAMERA_MOUNT[1],
                        "cam_z": CAMERA_MOUNT[2]},
}  # fmt: skip


def test_every_model_parameter_that_carries_a_fact_has_its_default():
    from fmus import MODELS, model_class

    seen = {}
    for name in MODELS:
        for var in model_class(name).VARIABLES:
            if var.name in ("half_size", "cam_offset") or var.name in ("cam_x", "cam_y", "cam_z"):
                seen.setdefault(name, {})[var.name] = var.start
    assert seen == CARRIERS


@pytest.mark.parametrize("model", sorted(CARRIERS))
def test_the_built_fmus_describe_the_facts(fmu, model):
    """What a tool reads through FMI: the model description's start values."""
    starts = {v.name: v.start for v in read_model_description(str(fmu(model))).modelVariables}
    for name, value in CARRIERS[model].items():
        assert float(starts[name]) == value, (model, name)


def test_the_estimators_and_the_scene_take_the_facts():
    import inspect

    from estimators.imaging.projection import camera_pose, random_view, target_vertices
    from estimators.imaging.scene import Decoy, Scene, place_decoys
    from estimators.vision.equations import VisionParameters

    assert VisionParameters().half_size == TARGET_HALF_SIDE
    assert VisionParameters().cam_offset == -CAMERA_MOUNT[2]
    assert Scene().half_size == TARGET_HALF_SIDE
    assert Decoy("rect", 0.0, 0.0).half_x == Decoy("rect", 0.0, 0.0).half_y == TARGET_HALF_SIDE
    for function in (random_view, place_decoys):
        assert inspect.signature(function).parameters["half_size"].default == TARGET_HALF_SIDE
    assert inspect.signature(camera_pose).parameters["offset"].default == CAMERA_MOUNT
    s = TARGET_HALF_SIDE
    corners = target_vertices((0.0, 0.0, 0.0, 0.0), s)
    assert corners.tolist() == [[sx * s, sy * s, 0.0] for sx, sy in TARGET_VERTEX_SIGNS]
