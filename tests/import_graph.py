"""The package's import graph, measured the way issue 12 counts it.

Every import statement counts, the ones inside functions too (grimp reads them all). Figures:

* ``cycles``: strongly connected components of more than one subpackage in the subpackage
  graph, plus module-level cycles inside one subpackage (``a.x <-> a.y``);
* ``upward``: module imports that run up :data:`LAYERS` (same order as the import-linter
  contract in pyproject.toml);
* ``function_level``: import statements of the package's own modules that sit inside a function
  or method body (``if TYPE_CHECKING:`` blocks do not count);
* ``function_level_internal``: those of them that import ``softwave_cad`` itself.

Run ``python tests/import_graph.py`` to print the figures.
"""

from __future__ import annotations

import ast
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import grimp

ROOT_PACKAGE = "softwave_cad"
PACKAGE_DIR = Path(__file__).resolve().parents[1] / ROOT_PACKAGE

#: Layers from top to bottom; a layer may import any layer below it, never one above.
#: Subpackages on one line are independent of each other.
LAYERS: tuple[tuple[str, ...], ...] = (
    ("cli",),
    ("bench",),
    ("pipeline",),
    ("report", "checks"),
    ("strain", "predict"),
    ("analysis",),
    ("export", "proof"),
    ("occ",),
    ("kernels",),
    ("parts",),
    ("routing",),
    ("geometry",),
    ("layout",),
    ("wave",),
    ("design",),
    ("foundation",),
)


def subpackage(module: str) -> str:
    """``softwave_cad.parts.cores`` -> ``parts``; the root package itself -> ``""``."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def layer_index(sub: str) -> int | None:
    for i, names in enumerate(LAYERS):
        if sub in names:
            return i
    return None


@dataclass(frozen=True)
class GraphFigures:
    cycles: list[list[str]]
    upward: list[tuple[str, str]]
    sibling: list[tuple[str, str]]
    function_level: int
    function_level_internal: int

    def summary(self) -> dict[str, int]:
        return {"cycles": len(self.cycles), "upward_edges": len(self.upward),
                "sibling_edges": len(self.sibling), "function_level_imports": self.function_level,
                "function_level_internal": self.function_level_internal}


def _edges(graph: grimp.ImportGraph) -> Iterable[tuple[str, str]]:
    for importer in graph.modules:
        for imported in graph.find_modules_directly_imported_by(importer):
            yield importer, imported


def _sccs(nodes: set[str], adj: dict[str, set[str]]) -> list[list[str]]:
    """Tarjan's strongly connected components with more than one node."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in adj.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(nodes):
        if v not in index:
            visit(v)
    return out


def _function_level_unique() -> tuple[int, int]:
    total = internal = 0
    for path in PACKAGE_DIR.rglob("*.py"):
        tree = ast.parse(path.read_text(), str(path))
        seen: set[int] = set()
        for node in ast.walk(tree):
            if not isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                continue
            for inner in ast.walk(node):
                if isinstance(inner, ast.Import | ast.ImportFrom) and id(inner) not in seen:
                    seen.add(id(inner))
                    total += 1
                    if isinstance(inner, ast.ImportFrom):
                        own = inner.level > 0 or (inner.module or "").startswith(ROOT_PACKAGE)
                    else:
                        own = any(a.name.startswith(ROOT_PACKAGE) for a in inner.names)
                    internal += own
    return total, internal


def measure() -> GraphFigures:
    """Build the graph (grimp, function-level imports included) and count."""
    graph = grimp.build_graph(ROOT_PACKAGE, cache_dir=None)
    sub_adj: dict[str, set[str]] = {}
    mod_adj: dict[str, set[str]] = {}
    upward: list[tuple[str, str]] = []
    sibling: list[tuple[str, str]] = []
    for a, b in _edges(graph):
        sa, sb = subpackage(a), subpackage(b)
        if sa and sb and sa != sb:
            sub_adj.setdefault(sa, set()).add(sb)
            ia, ib = layer_index(sa), layer_index(sb)
            if ia is not None and ib is not None:
                if ib < ia:
                    upward.append((a, b))
                elif ib == ia:
                    sibling.append((a, b))
        elif sa and sa == sb:
            mod_adj.setdefault(a, set()).add(b)
    cycles = _sccs(set(sub_adj) | {b for v in sub_adj.values() for b in v}, sub_adj)
    # module cycles inside one subpackage (a package's __init__ importing its modules is fine)
    inner = {a: {b for b in bs if not graph.is_module_squashed(b) and b != a} for a, bs in
             mod_adj.items()}
    for comp in _sccs(set(inner) | {b for v in inner.values() for b in v}, inner):
        cycles.append(comp)
    fl_total, fl_internal = _function_level_unique()
    return GraphFigures(cycles, sorted(upward), sorted(sibling), fl_total, fl_internal)


if __name__ == "__main__":
    figures = measure()
    print(figures.summary())
    for comp in figures.cycles:
        print("cycle:", " <-> ".join(comp))
    for a, b in figures.upward:
        print("upward:", a, "->", b)
    for a, b in figures.sibling:
        print("sibling:", a, "->", b)
