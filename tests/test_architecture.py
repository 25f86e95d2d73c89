"""The layering the architecture promises (docs/architecture.md), checked on the source.

Four packages, each importing only the ones below it::

    quadtrack            the application: models by name, the mission, campaigns, the CLI
      orchestrator       the generic co-simulation master (knows no model)
      fmus               the models and their FMI adapters
        estimators       estimation, vision and geometry maths (no FMI)

``orchestrator`` and ``fmus`` are independent of each other. Inside each package the
sub-packages (and its top-level modules) form no cycle either; no module grows past about
400 lines; the core names nothing of the project; and the public APIs the README shows work.
"""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from graphlib import CycleError, TopologicalSorter
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("estimators", "fmus", "orchestrator", "quadtrack")
#: What each package may import of the others.
ALLOWED = {
    "estimators": set(),
    "fmus": {"estimators"},
    "orchestrator": set(),
    "quadtrack": {"estimators", "fmus", "orchestrator"},
}


def _modules() -> dict[str, Path]:
    out = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = path
    return out


MODULES = _modules()


def _imports(name: str, path: Path) -> set[str]:
    """Project modules imported by ``name`` anywhere in its body (lazy imports included)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                prefix = ".".join(base + ([node.module] if node.module else []))
            else:
                prefix = node.module or ""
            targets = [prefix] + [f"{prefix}.{alias.name}" for alias in node.names]
        else:
            continue
        for target in targets:
            while target and target not in MODULES:
                target = target.rpartition(".")[0]
            if target and target != name:
                found.add(target)
    return found


GRAPH = {name: _imports(name, path) for name, path in MODULES.items()}


def _is(name: str, prefixes) -> bool:
    return any(name == p or name.startswith(p + ".") for p in prefixes)


def _edges_without_reexports() -> dict[str, set[str]]:
    """The graph without a package ``__init__``'s imports of its own sub-modules (a lazy or
    plain re-export of its public API)."""
    return {
        n: {d for d in deps if not d.startswith(n + ".")} if MODULES[n].name == "__init__.py"
        else set(deps)
        for n, deps in GRAPH.items()
    }  # fmt: skip


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    try:
        list(TopologicalSorter(graph).static_order())
    except CycleError as error:
        return list(error.args[1])
    return None


def test_the_import_graph_has_no_cycle():
    cycle = _cycle(_edges_without_reexports())
    assert cycle is None, f"import cycle: {' -> '.join(cycle)}"


def _unit(name: str, parent: str) -> str | None:
    """The direct child of package ``parent`` that module ``name`` belongs to (a sub-package
    or a top-level module), or None for ``parent`` itself and modules outside it."""
    if not name.startswith(parent + "."):
        return None
    return parent + "." + name[len(parent) + 1 :].split(".")[0]


def _packages() -> list[str]:
    return sorted(n for n, p in MODULES.items() if p.name == "__init__.py")


@pytest.mark.parametrize("parent", [""] + _packages())
def test_no_package_level_cycle(parent):
    """Collapse every module to the child of ``parent`` it lives in (for "": to its top-level
    package): the children import each other without a cycle."""
    graph: dict[str, set[str]] = {}
    for name, deps in _edges_without_reexports().items():
        unit = name.split(".")[0] if not parent else _unit(name, parent)
        if unit is None:
            continue
        graph.setdefault(unit, set())
        for dep in deps:
            target = dep.split(".")[0] if not parent else _unit(dep, parent)
            if target is not None and target != unit:
                graph[unit].add(target)
    cycle = _cycle(graph)
    assert cycle is None, f"cycle between the parts of {parent or 'the project'}: " + " -> ".join(
        cycle
    )


def test_each_package_imports_only_the_ones_below_it():
    offenders = {}
    for name, deps in GRAPH.items():
        top = name.split(".")[0]
        bad = sorted(d for d in deps if d.split(".")[0] not in ALLOWED[top] | {top})
        if bad:
            offenders[name] = bad
    assert offenders == {}


def test_the_dependency_rule_is_not_vacuous():
    # the rule above must see real edges: fmus uses estimators, quadtrack the rest
    assert any(_is(d, ("estimators",)) for n, deps in GRAPH.items() if _is(n, ("fmus",))
               for d in deps)  # fmt: skip
    used = {d.split(".")[0] for n, deps in GRAPH.items() if _is(n, ("quadtrack",)) for d in deps}
    assert {"fmus", "orchestrator"} <= used


def test_no_module_is_over_about_400_lines():
    lengths = {n: len(p.read_text().splitlines()) for n, p in MODULES.items()}
    assert {n: k for n, k in lengths.items() if k > 420} == {}


def _docstrings(tree: ast.AST) -> set[int]:
    """ids of the string constants that are docstrings (of a module, class or function)."""
    ids = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                ids.add(id(body[0].value))
    return ids


def project_names_in(path: Path) -> list[str]:
    """Every identifier, attribute or string (docstrings aside) of ``path`` that names the
    project (``quadtrack`` in any case)."""
    tree = ast.parse(path.read_text())
    docs = _docstrings(tree)
    found = []
    for node in ast.walk(tree):
        text = None
        if isinstance(node, ast.Name):
            text = node.id
        elif isinstance(node, ast.Attribute):
            text = node.attr
        elif isinstance(node, ast.alias):
            text = node.name
        elif isinstance(node, ast.arg):
            text = node.arg
        elif isinstance(node, ast.FunctionDef | ast.ClassDef):
            text = node.name
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            text = None if id(node) in docs else node.value
        if text is not None and "quadtrack" in text.lower():
            found.append(f"{path.relative_to(ROOT)}:{getattr(node, 'lineno', '?')}: {text!r}")
    return found


def test_the_core_names_nothing_of_the_project():
    core = [p for n, p in MODULES.items() if _is(n, ("orchestrator",))]
    assert len(core) > 20
    assert [hit for path in core for hit in project_names_in(path)] == []


def test_the_name_check_finds_a_project_name(tmp_path):
    bad = ROOT / "orchestrator" / "_probe_for_test.py"
    try:
        bad.write_text('"""quadtrack in a docstring is fine."""\nNAME = "QUADTRACK_X"\n')
        assert [h.split(": ", 1)[1] for h in project_names_in(bad)] == ["'QUADTRACK_X'"]
    finally:
        bad.unlink()


def test_importing_the_core_does_not_load_the_project():
    code = (
        "import sys, orchestrator, orchestrator.config, orchestrator.simulation, "
        "orchestrator.ssp.writer, orchestrator.single\n"
        "print(sorted({m.split('.')[0] for m in sys.modules} & "
        "{'fmus', 'estimators', 'quadtrack', 'pythonfmu', 'pythonfmu3', 'filterpy', "
        "'matplotlib'}))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


def test_the_core_runs_foreign_fmus_alone(test_fmus, tmp_path):
    """In a fresh interpreter, ``from orchestrator import run`` on a config of FMUs written in
    C runs, and nothing of the application, pythonfmu, filterpy or matplotlib is imported."""
    if "CGain" not in test_fmus:
        pytest.skip("no C compiler")
    code = (
        "import sys\n"
        "from orchestrator import run\n"
        f"fmu = {str(test_fmus['CGain'])!r}\n"
        "system = {'experiment': {'stop': 0.01, 'step': 0.001},\n"
        "          'components': {'a': {'fmu': fmu, 'parameters': {'k': 2.0}},\n"
        "                         'b': {'fmu': fmu, 'start': {'u': 0.0}}},\n"
        "          'connections': ['a.y -> b.u']}\n"
        "result = run(system, out=sys.argv[1])\n"
        "print(len(result), result.dtype.names[:1])\n"
        "print(sorted({m.split('.')[0] for m in sys.modules} & "
        "{'fmus', 'estimators', 'quadtrack', 'pythonfmu', 'pythonfmu3', 'filterpy', "
        "'matplotlib'}))\n"
    )
    done = subprocess.run([sys.executable, "-c", code, str(tmp_path / "out")],
                          capture_output=True, text=True, cwd=tmp_path)  # fmt: skip
    assert done.returncode == 0, done.stderr
    rows, imported = done.stdout.strip().splitlines()
    assert rows == "11 ('time',)"
    assert imported == "[]"
    assert (tmp_path / "out" / "result.csv").read_text().startswith('"time",')


def test_the_public_api_of_the_readme():
    from quadtrack import load, run

    system = load("configs/paper.yaml", stop=0.02)
    assert [c.name for c in system.components][:2] == ["uav", "target"]
    result = run("configs/paper.yaml", stop=0.02, set={"uav.m": 0.7})
    assert result["time"][-1] == pytest.approx(0.02) and "uav.z" in result.dtype.names


def test_ci_runs_the_readmes_test_command():
    """.ci/run's pytest line is the README's (after its ``pip install``), word for word."""
    readme = (ROOT / "README.md").read_text()
    shown = re.search(r'pip install -e "\.\[test\]" && (python -m pytest[^\n]*)', readme)
    ci = [line for line in (ROOT / ".ci" / "run").read_text().splitlines()
          if line.startswith("python -m pytest")]  # fmt: skip
    assert shown is not None and ci == [shown.group(1)], (shown, ci)
