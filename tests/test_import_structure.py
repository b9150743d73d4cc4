"""The import structure of ``src/photogram``: no import cycles, no private names borrowed across modules.

Every module is parsed with :mod:`ast` (nothing is imported), and every ``import`` statement counts:
module-level ones and the lazy ones inside functions alike, since a lazy import is still a dependency
and a cycle through one only waits for the first call to bite. ``importlib.import_module`` of a
constant name counts too; a computed name (``cli.py``'s loop over its command modules) is not seen.
``from photogram.a import b`` is an edge to the submodule ``photogram.a.b`` when that module exists,
else to ``photogram.a`` (whose ``__init__`` runs). The parent-package import Python performs
implicitly is not an edge.

A private name (one leading underscore, not a dunder) belongs to its module: importing it into another
module means the helper is really shared and should be public (rename it) or the code should move.
Private *modules* (``photogram._kernels``, ``commands/_common.py``) are package-internal helpers and
are allowed.

``python tests/test_import_structure.py`` prints the package-level dependency graph (the layer
picture of ``docs/architecture.md``) and whatever the tests below would report.
"""

from __future__ import annotations

import ast
import functools
from dataclasses import dataclass
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = "photogram"


@dataclass(frozen=True)
class ImportEdge:
    """One import of a photogram module by another."""

    importer: str  # dotted module name
    imported: str  # dotted module name (resolved to a submodule where the name is one)
    names: tuple[str, ...]  # the names of ``from X import a, b`` (empty for ``import X``)
    path: str  # the importer's file, relative to the repository root
    line: int
    lazy: bool  # inside a function body rather than run at import time
    submodule: bool = False  # ``from photogram.a import b`` with ``b`` a module: the edge goes to it

    def where(self) -> str:
        return f"{self.path}:{self.line} ({'function-level' if self.lazy else 'module-level'})"


def module_files(src: Path = SRC) -> dict[str, Path]:
    """Dotted module name -> file, for every module of the package (``__init__.py`` names the package)."""
    out = {}
    for path in sorted((src / PACKAGE).rglob("*.py")):
        parts = list(path.relative_to(src).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def _statements_with_depth(tree: ast.Module):
    """(node, lazy) for every import statement, and every ``importlib.import_module("constant")`` call;
    lazy when it sits inside a function body (a class body runs at import time)."""
    stack: list[tuple[ast.AST, bool]] = [(tree, False)]
    while stack:
        node, lazy = stack.pop()
        for child in ast.iter_child_nodes(node):
            inner = lazy or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
            if isinstance(child, (ast.Import, ast.ImportFrom)):
                yield child, lazy
            elif (isinstance(child, ast.Call) and isinstance(child.func, ast.Attribute)
                  and child.func.attr == "import_module" and child.args and isinstance(child.args[0], ast.Constant)
                  and isinstance(child.args[0].value, str)):
                yield ast.Import([ast.alias(child.args[0].value)], lineno=child.lineno), lazy
            stack.append((child, inner))


def import_edges(src: Path = SRC) -> list[ImportEdge]:
    """Every import of a photogram module by a photogram module under ``src`` (see :func:`_import_edges`)."""
    if src == SRC:  # the package's own graph: parsed once per test session
        return list(_package_edges())
    return _import_edges(src)


@functools.lru_cache(maxsize=1)
def _package_edges() -> tuple[ImportEdge, ...]:
    return tuple(_import_edges(SRC))


def _import_edges(src: Path) -> list[ImportEdge]:
    """Every import of a photogram module by a photogram module, in file and line order."""
    modules = module_files(src)
    root = src.parent
    edges = []
    for name, path in modules.items():
        is_package = path.name == "__init__.py"
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        rel = str(path.relative_to(root))
        for node, lazy in _statements_with_depth(tree):
            if isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name == PACKAGE or alias.name.startswith(PACKAGE + "."):
                        target = alias.name
                        while target not in modules and "." in target:
                            target = target.rsplit(".", 1)[0]
                        edges.append(ImportEdge(name, target, (), rel, node.lineno, lazy))
                continue
            if node.level:
                base = name.split(".") if is_package else name.split(".")[:-1]
                base = base[:len(base) - (node.level - 1)]
                source = ".".join([*base, node.module] if node.module else base)
            else:
                source = node.module or ""
            if source != PACKAGE and not source.startswith(PACKAGE + "."):
                continue
            plain = []
            for alias in node.names:
                sub = f"{source}.{alias.name}"
                if sub in modules:
                    edges.append(ImportEdge(name, sub, (alias.name,), rel, node.lineno, lazy, submodule=True))
                else:
                    plain.append(alias.name)
            if plain:
                edges.append(ImportEdge(name, source, tuple(plain), rel, node.lineno, lazy))
    edges = [e for e in edges if e.importer != e.imported]
    return sorted(edges, key=lambda e: (e.path, e.line, e.imported))


def strongly_connected(graph: dict[str, set[str]]) -> list[list[str]]:
    """Tarjan's strongly connected components with more than one module, each sorted, in sorted order."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    out: list[list[str]] = []
    counter = 0
    for start in sorted(graph):
        if start in index:
            continue
        work = [(start, iter(sorted(graph.get(start, ()))))]
        index[start] = low[start] = counter
        counter += 1
        stack.append(start)
        on_stack.add(start)
        while work:
            node, children = work[-1]
            advanced = False
            for child in children:
                if child not in index:
                    index[child] = low[child] = counter
                    counter += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph.get(child, ())))))
                    advanced = True
                    break
                if child in on_stack:
                    low[node] = min(low[node], index[child])
            if advanced:
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1:
                    out.append(sorted(component))
    return sorted(out)


def simple_cycles(graph: dict[str, set[str]], component: list[str], limit: int = 20) -> list[list[str]]:
    """The elementary cycles inside one strongly connected component (at most ``limit``), each starting
    at its smallest module, shortest first."""
    members = sorted(component)
    out: list[list[str]] = []
    for k, start in enumerate(members):
        allowed = set(members[k:])  # cycles through an earlier module were found from it already
        path = [start]
        work = [iter(sorted(graph.get(start, set()) & allowed))]
        while work and len(out) < 10 * limit:
            child = next(work[-1], None)
            if child is None:
                work.pop()
                path.pop()
            elif child == start:
                out.append([*path, start])
            elif child not in path:
                path.append(child)
                work.append(iter(sorted(graph.get(child, set()) & allowed)))
    return sorted(out, key=lambda c: (len(c), c))[:limit]


def import_cycles(edges: list[ImportEdge]) -> list[str]:
    """One message per strongly connected component of the module graph: a cycle and every edge inside."""
    graph: dict[str, set[str]] = {}
    for e in edges:
        graph.setdefault(e.importer, set()).add(e.imported)
    messages = []
    for component in strongly_connected(graph):
        members = set(component)
        cycles = "\n".join(f"      {' -> '.join(c)}" for c in simple_cycles(graph, component))
        inside = [e for e in edges if e.importer in members and e.imported in members]
        lines = "\n".join(f"      {e.importer} -> {e.imported}  [{', '.join(e.names) or 'import'}]  {e.where()}"
                          for e in inside)
        messages.append(f"  {len(component)} modules import each other: {', '.join(component)}\n"
                        f"    cycles:\n{cycles}\n    the imports inside:\n{lines}")
    return messages


def _is_private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def private_imports(edges: list[ImportEdge]) -> list[str]:
    """``from photogram.a import _name`` (a private name, not a submodule) in a module other than ``a``."""
    out = []
    for e in edges:
        private = [] if e.submodule else [n for n in e.names if _is_private(n)]
        if private:
            out.append(f"  {e.importer} imports {', '.join(private)} from {e.imported}  {e.where()}")
    return out


def package_graph(edges: list[ImportEdge]) -> dict[str, set[str]]:
    """The second-level picture: ``photogram.<package or module>`` -> the ones it imports."""
    def top(module: str) -> str:
        return ".".join(module.split(".")[:2])

    graph: dict[str, set[str]] = {}
    for e in edges:
        a, b = top(e.importer), top(e.imported)
        graph.setdefault(a, set())
        if a != b and b != PACKAGE:
            graph[a].add(b)
    return graph


# ---------------------------------------------------------------------------------------------- tests


def test_the_graph_sees_the_package() -> None:
    modules = module_files()
    edges = import_edges()
    assert "photogram.ba.reconstruction" in modules and "photogram.camera" in modules
    # both kinds of import are found, and a submodule named in ``from X import sub`` is resolved
    assert any(not e.lazy for e in edges) and any(e.lazy for e in edges)
    assert all(e.imported in modules for e in edges)
    assert any(e.importer == "photogram.camera" and e.imported == "photogram.camera.camera" for e in edges)


def test_no_import_cycles() -> None:
    cycles = import_cycles(import_edges())
    assert not cycles, ("import cycles among photogram modules (all imports counted, function-level ones "
                        "included):\n" + "\n".join(cycles))


def test_no_private_names_imported_across_modules() -> None:
    found = private_imports(import_edges())
    assert not found, ("private names imported into another module (make the helper public, or move it):\n"
                       + "\n".join(found))


def test_bundle_adjustment_does_not_depend_on_georeferencing() -> None:
    """ba/ adjusts what it is given; whether GPS priors apply and the Sim3 onto them are decided above it,
    in the mapper (see docs/architecture.md)."""
    above = {"photogram.georef", "photogram.geo", "photogram.sfm", "photogram.pipeline", "photogram.commands",
             "photogram.cli"}
    found = [f"  {e.importer} -> {e.imported}  {e.where()}" for e in import_edges()
             if e.importer.startswith("photogram.ba") and ".".join(e.imported.split(".")[:2]) in above]
    assert not found, "bundle adjustment imports a layer above it:\n" + "\n".join(found)


def test_the_checks_catch_what_they_should(tmp_path: Path) -> None:
    pkg = tmp_path / PACKAGE
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "sub" / "__init__.py").write_text("from .a import public\n")
    (pkg / "sub" / "a.py").write_text("def f():\n    from photogram.b import _helper\n\npublic = 1\n")
    (pkg / "b.py").write_text("from photogram.sub import a\n\ndef _helper():\n    pass\n")
    edges = import_edges(tmp_path)
    pairs = {(e.importer, e.imported, e.lazy) for e in edges}
    assert pairs == {("photogram.sub", "photogram.sub.a", False), ("photogram.sub.a", "photogram.b", True),
                     ("photogram.b", "photogram.sub.a", False)}
    [cycle] = import_cycles(edges)
    assert "photogram.b -> photogram.sub.a -> photogram.b" in cycle
    assert "photogram/sub/a.py:2 (function-level)" in cycle
    [private] = private_imports(edges)
    assert "photogram.sub.a imports _helper from photogram.b" in private


if __name__ == "__main__":  # pragma: no cover - a report for people
    all_edges = import_edges()
    for package, imports in sorted(package_graph(all_edges).items()):
        print(f"{package:32s} -> {', '.join(sorted(i.removeprefix(PACKAGE + '.') for i in imports))}")
    print("\n".join(import_cycles(all_edges)) or "no cycles")
    print("\n".join(private_imports(all_edges)) or "no private imports")
