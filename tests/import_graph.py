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
import tomllib
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import grimp

ROOT_PACKAGE = "softwave_cad"
PACKAGE_DIR = Path(__file__).resolve().parents[1] / ROOT_PACKAGE

def contract_layers(pyproject: Path = PACKAGE_DIR.parent / "pyproject.toml"
                    ) -> tuple[tuple[str, ...], ...]:
    """Layers of the import-linter ``layers`` contract, top to bottom; names on one layer
    ("a | b") are independent of each other."""
    config = tomllib.loads(pyproject.read_text())["tool"]["importlinter"]
    contract = next(c for c in config["contracts"] if c.get("id") == "layers")
    return tuple(tuple(n.strip() for n in layer.split("|")) for layer in contract["layers"])


#: Layers from top to bottom (the contract in pyproject.toml); a layer may import any layer
#: below it, never one above.
LAYERS = contract_layers()


def subpackage(module: str) -> str:
    """``softwave_cad.parts.cores`` -> ``parts``; the root package itself -> ``""``."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def layer_index(sub: str, layers: tuple[tuple[str, ...], ...] = LAYERS) -> int | None:
    for i, names in enumerate(layers):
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


def function_level_imports(package: str = ROOT_PACKAGE, package_dir: Path = PACKAGE_DIR
                           ) -> list[tuple[str, int, str, bool]]:
    """(file, line, imported module as written, imports the package itself) of every import
    inside a function body."""
    out = []
    for path in sorted(package_dir.rglob("*.py")):
        tree = ast.parse(path.read_text(), str(path))
        seen: set[int] = set()
        for node in ast.walk(tree):
            if not isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                continue
            for inner in ast.walk(node):
                if isinstance(inner, ast.Import | ast.ImportFrom) and id(inner) not in seen:
                    seen.add(id(inner))
                    if isinstance(inner, ast.ImportFrom):
                        own = inner.level > 0 or (inner.module or "").startswith(package)
                        target = "." * inner.level + (inner.module or "")
                    else:
                        own = any(a.name.startswith(package) for a in inner.names)
                        target = ", ".join(a.name for a in inner.names)
                    out.append((str(path.relative_to(package_dir.parent)), inner.lineno, target,
                                own))
    return out


def all_imports(package_dir: Path = PACKAGE_DIR) -> list[tuple[str, int, str]]:
    """(file, line, imported module as written) of every import statement, any level."""
    out = []
    for path in sorted(package_dir.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            rel = str(path.relative_to(package_dir.parent))
            if isinstance(node, ast.ImportFrom):
                out.append((rel, node.lineno, "." * node.level + (node.module or "")))
            elif isinstance(node, ast.Import):
                out.extend((rel, node.lineno, a.name) for a in node.names)
    return out


def measure(package: str = ROOT_PACKAGE, package_dir: Path = PACKAGE_DIR,
            layers: tuple[tuple[str, ...], ...] = LAYERS) -> GraphFigures:
    """Build the graph (grimp, function-level imports included) and count. ``package`` has
    to be importable (on ``sys.path``)."""
    graph = grimp.build_graph(package, cache_dir=None)
    sub_adj: dict[str, set[str]] = {}
    mod_adj: dict[str, set[str]] = {}
    upward: list[tuple[str, str]] = []
    sibling: list[tuple[str, str]] = []
    for a, b in _edges(graph):
        sa, sb = subpackage(a), subpackage(b)
        if sa and sb and sa != sb:
            sub_adj.setdefault(sa, set()).add(sb)
            ia, ib = layer_index(sa, layers), layer_index(sb, layers)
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
    fl = function_level_imports(package, package_dir)
    return GraphFigures(cycles, sorted(upward), sorted(sibling), len(fl),
                        sum(own for *_, own in fl))


if __name__ == "__main__":
    figures = measure()
    print(figures.summary())
    for comp in figures.cycles:
        print("cycle:", " <-> ".join(comp))
    for a, b in figures.upward:
        print("upward:", a, "->", b)
    for a, b in figures.sibling:
        print("sibling:", a, "->", b)
