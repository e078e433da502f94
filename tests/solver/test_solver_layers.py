"""The reference solver's modules import only the layers below them (kernels -> scheme -> runner)."""

import ast
from pathlib import Path

import reference_solver

PACKAGE = Path(reference_solver.__file__).parent

LAYERS = [
    {"layout", "numba_cache", "geometry"},
    {"kernels", "eos", "motion"},
    {"options", "equations", "kernel_verification", "sources"},
    {"config", "neighbours", "params"},
    {"variant"},
    {"thin_bodies", "shifting", "pair_lists", "kernel_correction", "pair_terms"},
    {"wall_states", "pair_loop"},
    {"scheme", "faults", "loop_compiler"},
    {"integrators", "probes", "health", "initial_state"},
    {"run_state"},
    {"runner"},
]
"""Each module's rank; a module may import modules of a lower rank only (``__init__`` imports anything)."""

RANK = {name: rank for rank, names in enumerate(LAYERS) for name in names}


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level == 1:
            if node.module:
                names.add(node.module.split(".")[0])
            else:  # ``from . import __version__``: the package itself
                names.add("__init__")
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("reference_solver."):
            names.add(node.module.split(".")[1])
    return names


def test_every_module_has_a_layer():
    modules = {p.stem for p in PACKAGE.glob("*.py")} - {"__init__"}
    assert modules == set(RANK)


def test_no_import_reaches_up_or_sideways():
    bad = []
    for path in PACKAGE.glob("*.py"):
        if path.stem == "__init__":
            continue
        for target in _imports(path) - {"__init__"}:
            if RANK[target] >= RANK[path.stem]:
                bad.append(f"{path.stem} imports {target}")
    assert bad == []


def test_layout_is_the_ground_floor():
    assert _imports(PACKAGE / "layout.py") == set()
