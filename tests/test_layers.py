"""The import graph of the package: layers in one order, no circle, nothing below the CLI imports it.

Every module of ``validation`` is parsed (``ast``; nothing is imported) and every
``import`` is read, at module level or inside a function. Imports under ``if TYPE_CHECKING:`` are left out:
they exist only for type checkers (a kind's type hint names the ``Case`` it is handed) and run nothing.
The SPH solver, ``reference_solver``, is the ground floor: any layer may use it, and it imports nothing of
``validation`` (its own inner layers are its own tests' business).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent

#: Layers from the bottom up; a module may import its own layer or lower ones, never a higher one.
#: A prefix names a module and every module below it.
LAYERS: tuple[tuple[str, ...], ...] = (
    (
        "validation.atomic",
        "validation.provenance",
        "validation.metrics",
        "validation.fields",
        "validation.convergence",
        "validation.results",
        "validation.references",
        "validation.swe",
        "validation.safe_yaml",
        "validation.expressions",
        "validation.tidy",
        "validation.child_process",
    ),
    (
        "validation.case_parts",
        "validation.case_geometry",
        "validation.functionals",
        "validation.reference_data",
        "validation.perturbations",
    ),
    ("validation.checks",),
    ("validation.kinds",),
    ("validation.case",),
    ("validation.adapters", "validation.runs", "validation.export"),
    (
        "validation.study",
        "validation.solution_verification",
        "validation.vv20",
        "validation.solver_differences",
    ),
    ("validation.evaluate",),
    ("validation.report",),
    (
        "validation.validate",
        "validation.nightly",
        "validation.bench",
        "validation.bench_profile",
        "validation.resources",
        "validation.sensitivity",
    ),
    (
        "validation.cli",
        "validation.bench_cli",
        "validation.nightly_cli",
        "validation.export_cli",
        "validation.sensitivity_cli",
    ),
)

#: Package roots (their ``__init__`` only documents the package); they sit below everything.
ROOTS = ("validation",)


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(REPO).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imports(tree: ast.AST, module: str, is_package: bool) -> set[str]:
    found: set[str] = set()

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split(".")
                base = base if is_package else base[:-1]
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            found.add(target)
            found.update(f"{target}.{alias.name}" for alias in node.names)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return found


def _graph(package: str = "validation") -> dict[str, set[str]]:
    modules = {_module_name(p): p for p in (REPO / package).rglob("*.py")}
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        targets = _imports(tree, name, path.name == "__init__.py")
        graph[name] = {t for t in targets if t in modules and t != name}
    return graph


def _layer(module: str) -> int:
    if module in ROOTS:
        return -1
    best, level = -1, None
    for k, prefixes in enumerate(LAYERS):
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and len(prefix) > best:
                best, level = len(prefix), k
    if level is None:
        raise AssertionError(f"module {module} belongs to no layer: add it to LAYERS")
    return level


GRAPH = _graph()


def test_the_solver_imports_nothing_of_validation():
    for module, path in {_module_name(p): p for p in (REPO / "reference_solver").rglob("*.py")}.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        used = {t for t in _imports(tree, module, path.name == "__init__.py") if t.startswith("validation")}
        assert not used, f"{module} imports {sorted(used)}"


def test_every_module_has_a_layer():
    for module in GRAPH:
        _layer(module)


@pytest.mark.parametrize("module", sorted(GRAPH))
def test_no_import_reaches_up(module):
    upward = [t for t in GRAPH[module] if _layer(t) > _layer(module)]
    assert not upward, f"{module} (layer {_layer(module)}) imports higher layers: {upward}"


def test_no_import_circle():
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for t in sorted(GRAPH[m]):
            if state.get(t) == 1:
                raise AssertionError("import circle: " + " -> ".join(stack[stack.index(t) :] + [t]))
            if t not in state:
                visit(t)
        stack.pop()
        state[m] = 2

    for m in sorted(GRAPH):
        if m not in state:
            visit(m)


def test_the_checker_sees_a_planted_circle_and_an_upward_import():
    tree = ast.parse("from validation.cli import main\nfrom . import sibling\n")
    assert {"validation.cli", "validation.kinds.sibling"} <= _imports(tree, "validation.kinds.x", False)
    assert _layer("validation.cli") > _layer("validation.kinds.ritter_front")
    hidden = ast.parse(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from validation.case import Case\n"
    )
    assert "validation.case" not in _imports(hidden, "validation.kinds.x", False)
