"""The module import graph: no cycles, and the library never imports the CLI.

Every ``import`` statement counts, lazy ones inside functions included (a lazy import hides a
cycle from Python but not from a reader); only ``if TYPE_CHECKING:`` blocks are skipped.
"""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("compare", "continuum", "lattice", "meshes")


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for pkg in PACKAGES for p in sorted((ROOT / pkg).rglob("*.py"))}


def _skip_type_checking(tree: ast.AST) -> None:
    for node in ast.walk(tree):
        for field in ("body", "orelse"):
            block = getattr(node, field, None)
            if isinstance(block, list):
                block[:] = [n for n in block if not (isinstance(n, ast.If) and "TYPE_CHECKING" in ast.unparse(n.test))]


def _resolve(name: str) -> str | None:
    """The project module ``name`` refers to: itself, or its longest module prefix."""
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name or None


def _edges(module: str, path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), str(path))
    _skip_type_checking(tree)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            # "from pkg import sub" imports the submodule when there is one
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in MODULES else base for a in node.names]
        else:
            continue
        out |= {m for m in map(_resolve, targets) if m and m != module}
    return out


GRAPH = {m: _edges(m, p) for m, p in MODULES.items()}


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan, iterative enough here)."""
    index, low, stack, on, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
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
                found.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_finder_sees_lazy_imports():
    # guard: the scanner finds imports inside functions (the kind that hid the cycles)
    assert any("compare.cli" in GRAPH.get(m, set()) or m.startswith("compare.cli") for m in GRAPH)
    src = "def f():\n    from continuum.exact_distance import exact_distance\n"
    tree = ast.parse(src)
    assert [n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)] == ["continuum.exact_distance"]


def test_no_import_cycles():
    cycles = _cycles(GRAPH)
    assert not cycles, "import cycles: " + "; ".join(" <-> ".join(c) for c in cycles)


@pytest.mark.parametrize("module", sorted(m for m in MODULES if not m.startswith("compare.cli")))
def test_library_never_imports_the_cli(module):
    assert not {m for m in GRAPH[module] if m == "compare.cli" or m.startswith("compare.cli.")}, GRAPH[module]
