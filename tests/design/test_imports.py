"""The package's import graph: no cycle, no upward import (README, "Repository layout").

Every ``import`` and ``from ... import`` of every module counts, also the ones inside functions
(a lazy import that closes a cycle is still a cycle: the two modules cannot be read or changed
one without the other). Parsed with :mod:`ast`; nothing is imported.
"""

from __future__ import annotations

import ast
import functools
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "src" / "telewing"


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _resolve(module: str, is_package: bool, node: ast.ImportFrom) -> str:
    if node.level == 0:
        return node.module or ""
    base = module.split(".")
    if not is_package:
        base = base[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


@functools.cache
def import_graph() -> dict[str, frozenset[str]]:
    """Module -> the telewing modules it imports (a ``from pkg import name`` of a submodule
    counts as importing that submodule)."""
    files = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    graph: dict[str, set[str]] = {}
    for module, path in files.items():
        is_package = path.name == "__init__.py"
        targets: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                targets.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom):
                base = _resolve(module, is_package, node)
                for alias in node.names:
                    sub = f"{base}.{alias.name}"
                    targets.add(sub if sub in files else base)
        graph[module] = frozenset(t for t in targets if t in files and t != module)
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def _without_package_inits(graph: dict[str, set[str]]) -> dict[str, set[str]]:
    """A package's ``__init__`` re-exports its submodules; a submodule importing a sibling
    through the package is an edge to that sibling, not to the package, so edges from a
    package to its own submodules are left out."""
    return {m: {t for t in ts if not t.startswith(m + ".")} for m, ts in graph.items()}


def test_the_import_graph_has_no_cycle():
    cycles = _cycles(_without_package_inits(import_graph()))
    assert not cycles, "import cycles: " + "; ".join(" <-> ".join(c) for c in cycles)


def test_the_cycle_finder_finds_a_cycle():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert _cycles(graph) == [["a", "b", "c"]]


@pytest.mark.parametrize("lower, upper", [
    ("telewing.fem", "telewing.contact"), ("telewing.fem", "telewing.equivalence"),
    ("telewing.fem", "telewing.study"), ("telewing.contact", "telewing.equivalence"),
    ("telewing.aero", "telewing.flutter"), ("telewing.flutter", "telewing.study"),
    ("telewing.report", "telewing.study"), ("telewing.io", "telewing.study"),
    ("telewing.report", "telewing.commands"), ("telewing.study", "telewing.commands"),
    ("telewing.io", "telewing.report"),
])
def test_no_upward_import(lower, upper):
    graph = import_graph()
    bad = sorted(f"{m} -> {t}" for m, ts in graph.items() if m.startswith(lower + ".")
                 or m == lower for t in ts if t == upper or t.startswith(upper + "."))
    assert not bad, f"{lower} must not import {upper}: " + ", ".join(bad)
