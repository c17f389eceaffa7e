"""tools/mutate.py and tools/seeded_bugs.py without running a mutation: the cache decorators moved below
their functions leave a module that behaves the same, and every seeded bug still applies to the code as
it is (its text occurs exactly once) and names tests that exist."""

from __future__ import annotations

import ast
import sys
import types
from pathlib import Path

import numpy as np

from tools.mutate import TARGETS, MutateConfig, undecorate_caches
from tools.seeded_bugs import BUGS

REPO = Path(__file__).resolve().parents[2]


def test_moving_the_cache_decorators_keeps_the_module(monkeypatch):
    source = (REPO / "nudge/anchoring.py").read_text()
    moved = undecorate_caches(source)
    assert "@functools.lru_cache" not in moved
    assert "\noperator = functools.lru_cache(maxsize=None)(operator)\n" in moved
    module = types.ModuleType("moved_anchoring")
    monkeypatch.setitem(sys.modules, "moved_anchoring", module)  # dataclasses look their module up
    exec(compile(moved, "moved_anchoring", "exec"), module.__dict__)
    from nudge.anchoring import operator
    from nudge.domains import get_domain

    layout = get_domain("nav2d").layout
    np.testing.assert_array_equal(module.operator(layout).flat, operator(layout).flat)
    assert module.operator(layout) is module.operator(layout)  # still cached


def test_every_target_and_seeded_bug_names_what_exists():
    for t in TARGETS.values():
        assert (REPO / t.source).is_file() and all((REPO / f).is_file() for f in t.tests)
    for b in BUGS:
        assert (REPO / b.file).read_text().count(b.old) == 1, b.what
        for node in b.tests:
            path, name = node.split("::")
            tree = ast.parse((REPO / path).read_text())
            assert name in {f.name for f in tree.body if isinstance(f, ast.FunctionDef)}, node
    MutateConfig().validate()


def test_a_rerun_of_survivors_needs_an_earlier_run_of_each_module(tmp_path):
    import json

    import pytest

    summary = tmp_path / "summary.json"
    with pytest.raises(ValueError, match="expected the summary.json of an earlier run"):
        MutateConfig(("wire",), again=summary).validate()
    summary.write_text(json.dumps({"wire": {"total": 96, "killed_total": 88, "survivors": []}}))
    MutateConfig(("wire",), again=summary).validate()
    with pytest.raises(ValueError, match=r"has no run of \['judging'\]"):
        MutateConfig(("wire", "judging"), again=summary).validate()
