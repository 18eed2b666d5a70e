"""Issue 12, item 7: no import cycle between raildyn's packages, deferred imports included.

``docs/architecture.md`` says nothing reaches back up. Imports inside functions hide a
cycle from Python but not from the reader, so every ``import`` statement of every module
counts (only ``if TYPE_CHECKING:`` blocks are left out). Two graphs are checked: modules
(a cycle that a deferred import merely postpones) and packages (``raildyn.scenarios``
importing ``raildyn.simulation`` that imports ``raildyn.scenarios``).
"""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[2] / "src"


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    skipped = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            skipped.update(id(n) for n in ast.walk(node))
    return skipped


def _imports(path: Path, modules: set[str]) -> set[str]:
    tree = ast.parse(path.read_text())
    skipped = _type_checking_nodes(tree)
    found = set()
    for node in ast.walk(tree):
        if id(node) in skipped:
            continue
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module)
            found.update(f"{node.module}.{a.name}" for a in node.names)
    resolved = set()
    for name in found:
        while name and name not in modules:
            name = name.rpartition(".")[0]
        if name.startswith("raildyn"):
            resolved.add(name)
    return resolved


def _graph() -> dict[str, set[str]]:
    paths = {_module_name(p): p for p in (SRC / "raildyn").rglob("*.py")}
    return {name: _imports(path, set(paths)) - {name} for name, path in paths.items()}


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    trail: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        trail.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return [*trail[trail.index(nxt) :], nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        state[node] = 2
        trail.pop()
        return None

    for start in sorted(graph):
        if start not in state and (found := visit(start)):
            return found
    return None


def _package(module: str) -> str:
    return ".".join(module.split(".")[:2])


def test_no_module_import_cycle():
    graph = _graph()
    # a package's __init__ re-exporting its modules is not a cycle: drop the edges from a
    # module to the package it belongs to
    for name, deps in graph.items():
        graph[name] = {d for d in deps if not name.startswith(d + ".")}
    assert _cycle(graph) is None


def test_no_package_import_cycle():
    packages: dict[str, set[str]] = {}
    for name, deps in _graph().items():
        targets = {_package(d) for d in deps} - {_package(name), "raildyn"}
        packages.setdefault(_package(name), set()).update(targets)
    assert _cycle(packages) is None
