"""The layers, read from the imports: reports -> (derive, numerics) only, numerics without SymPy, no
import cycle between the package's modules, and no comparison of chain names (chains are reached
through their adapters and the registries)."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("derive", "numerics", "reports")
CHAIN_NAMES = {"woodpile", "diatomic"}


def modules() -> dict[str, Path]:
    """Every module of the package by its dotted name under ``nanoptera`` (``reports.scenes.base``)."""
    out = {}
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            parts = path.relative_to(ROOT).with_suffix("").parts
            out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


def imports(name: str, path: Path) -> set[str]:
    """What ``name`` imports, anywhere in it (module level or inside a function), as dotted names
    relative to ``nanoptera`` for the package's own modules, or the top-level name of another."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {_own(a.name) for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                stem = ".".join(base + ([node.module] if node.module else []))
            else:
                stem = _own(node.module)
            found |= {f"{stem}.{a.name}" if f"{stem}.{a.name}" in MODULES else stem for a in node.names}
    return found


def _own(module: str) -> str:
    return module.removeprefix("nanoptera.") if module.startswith("nanoptera.") else module.split(".")[0]


MODULES = modules()
GRAPH = {name: imports(name, path) for name, path in MODULES.items()}


@pytest.mark.parametrize("layer,forbidden", [("derive", {"numerics", "reports"}),
                                              ("numerics", {"derive", "reports", "sympy"})])
def test_layers_import_only_downwards(layer, forbidden):
    bad = {m: sorted(i for i in imp if i.split(".")[0] in forbidden)
           for m, imp in GRAPH.items() if m.split(".")[0] == layer}
    assert not {m: b for m, b in bad.items() if b}


def test_no_import_cycle_between_modules():
    own = {m: {i for i in imp if i in MODULES and i != m} for m, imp in GRAPH.items()}
    state: dict[str, int] = {}

    def visit(m: str, path: list[str]) -> None:
        state[m] = 1
        for n in own[m]:
            if state.get(n) == 1:
                raise AssertionError(" -> ".join(path[path.index(n):] + [m, n]) if n in path else f"{m} -> {n}")
            if n not in state:
                visit(n, path + [m])
        state[m] = 2

    for m in own:
        if m not in state:
            visit(m, [])


def test_no_chain_name_is_compared():
    """``x == "woodpile"`` and the like: per-chain behaviour belongs to an adapter (reports.registry)
    or a lattice class (numerics.chains.LATTICES), not to a string test."""
    hits = []
    for name, path in MODULES.items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Compare):
                values = [node.left, *node.comparators]
                if any(isinstance(v, ast.Constant) and v.value in CHAIN_NAMES for v in values):
                    hits.append(f"{name}:{node.lineno}")
    assert not hits
