"""Who may import whom: runtime packages never import tools/, the client never imports the server, and
training never imports the server (what both need is in nudge/).

Read from the source (every import statement, lazy ones inside functions included), so a boundary broken in
a code path no test runs is still caught.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
RUNTIME = ("nudge", "service", "clients", "training")
FORBIDDEN = {package: {"tools"} for package in RUNTIME}
FORBIDDEN["clients"] = {"tools", "service", "training"}
FORBIDDEN["nudge"] = {"tools", "service", "clients", "training"}
FORBIDDEN["training"] = {"tools", "service"}


def imported_packages(path: Path) -> set[str]:
    """Top-level package of every absolute import in ``path``."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.add(node.module.split(".")[0])
    return out


@pytest.mark.parametrize("package", RUNTIME)
def test_runtime_packages_keep_their_boundaries(package):
    files = sorted((REPO / package).rglob("*.py"))
    assert files, f"no sources under {package}/"
    broken = {str(f.relative_to(REPO)): sorted(imported_packages(f) & FORBIDDEN[package]) for f in files}
    assert {f: b for f, b in broken.items() if b} == {}


def test_the_scan_sees_lazy_imports(tmp_path):
    # the check above must not be vacuous: an import inside a function counts
    f = tmp_path / "m.py"
    f.write_text("def f():\n    from service.engine import Engine\n    import tools.bench\n")
    assert imported_packages(f) == {"service", "tools"}


def module_name(path: Path, root: Path) -> str:
    """``root/nudge/domains/base.py`` -> ``nudge.domains.base``; a package's ``__init__.py`` is the package."""
    parts = list(path.relative_to(root).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def import_graph(root: Path, package: str) -> dict[str, set[str]]:
    """Module -> the modules of ``package`` it imports, read from every file under ``root/package`` (imports
    inside functions included). ``from a.b import c`` names module ``a.b.c`` when that is a module, else
    ``a.b``; importing a package is importing its ``__init__``."""
    files = {module_name(f, root): f for f in sorted((root / package).rglob("*.py"))}
    # C extensions are modules too (``from nudge.domains.reacher import _kernel``); they import nothing here
    extensions = {module_name(f, root) for f in (root / package).rglob("*.c") if "PyInit_" in f.read_text()}
    graph: dict[str, set[str]] = {name: set() for name in extensions}
    modules = set(files) | extensions

    def known(name: str) -> str | None:
        while name and name not in modules:  # `import a.b.c` of an attribute c: the module a.b holds it
            name = name.rpartition(".")[0]
        return name or None

    for name, path in files.items():
        edges = graph[name] = set()
        here = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:  # relative: from the package holding this module, `level - 1` packages up
                    anchor = here.split(".")[: len(here.split(".")) - (node.level - 1)]
                    base = ".".join(anchor + ([base] if base else []))
                targets = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in modules else base
                           for alias in node.names]
            else:
                continue
            edges.update(t for t in map(known, (t for t in targets if t.split(".")[0] == package))
                         if t and t != name)
    return graph


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One circle ``[a, b, ..., a]`` through each group of modules that import each other round (a strongly
    connected component, Tarjan's algorithm), sorted: empty where the graph has no circle."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    groups: list[set[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = set()
            while True:
                w = stack.pop()
                group.add(w)
                if w == v:
                    break
            if len(group) > 1:
                groups.append(group)

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return sorted(_circle_in(graph, g) for g in groups)


def _circle_in(graph: dict[str, set[str]], group: set[str]) -> list[str]:
    """The shortest circle through the first module of ``group`` (breadth first, inside the group)."""
    start = min(group)
    came_from = {start: None}
    frontier = [start]
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(graph[v] & group):
                if w == start:
                    path = [v]
                    while came_from[path[-1]] is not None:
                        path.append(came_from[path[-1]])
                    return [start, *reversed(path[:-1]), start] if len(path) > 1 else [start, v, start]
                if w not in came_from:
                    came_from[w] = v
                    nxt.append(w)
        frontier = nxt
    raise AssertionError(f"{sorted(group)} holds no circle")


def test_nudge_has_no_import_circle():
    # lazy imports count: an import inside a function only defers the circle to the first call
    cycles = import_cycles(import_graph(REPO, "nudge"))
    assert not cycles, "import circles in nudge/ (one per group of modules importing each other):\n" + \
        "\n".join(" -> ".join(c) for c in cycles)


def test_the_circle_scan_sees_a_planted_circle(tmp_path):
    # the check above must not be vacuous: a circle closed by a lazy import is found; a package's __init__
    # that reaches its machinery lazily, machinery that imports the spec and a C extension beside it, is none
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "sub" / "__init__.py").write_text("from pkg.sub.spec import X\ndef run():\n    from . import machine\n")
    (pkg / "sub" / "spec.py").write_text("X = 1\n")
    (pkg / "sub" / "machine.py").write_text("from pkg.sub import spec\nfrom pkg.sub import _kernel\n")
    (pkg / "sub" / "_kernel.c").write_text("PyMODINIT_FUNC PyInit__kernel(void);\n")
    graph = import_graph(tmp_path, "pkg")
    assert graph["pkg.sub"] == {"pkg.sub.spec", "pkg.sub.machine"}
    assert graph["pkg.sub.machine"] == {"pkg.sub.spec", "pkg.sub._kernel"}
    assert import_cycles(graph) == []
    (pkg / "sub" / "spec.py").write_text("X = 1\ndef f():\n    from pkg.sub.machine import Y\n")
    assert import_cycles(import_graph(tmp_path, "pkg")) == [["pkg.sub.machine", "pkg.sub.spec", "pkg.sub.machine"]]
