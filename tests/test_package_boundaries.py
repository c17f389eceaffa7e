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
