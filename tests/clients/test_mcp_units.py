"""Every change an MCP answer carries is in the domain's display unit, worked out by hand here: reacher cm
(100 per metre), nav2d cells (the 31-point grid spans the unit arena: 30 cells per arena unit); the
numbers are the typed client's plane changes, converted."""

from __future__ import annotations

import anyio
import pytest
from mcp import Client

from clients.client import NudgeClient
from clients.examples import example_trajectory
from clients.mcp.config import McpConfig
from clients.mcp.server import build

CELLS_PER_ARENA_UNIT = 31 - 1


def _call(target: str, name: str, args: dict):
    async def main():
        async with Client(build(McpConfig(target=target, timeout=60))) as c:
            return await c.call_tool(name, args)
    return anyio.run(main)


def test_nav2d_asks_and_changes_are_in_cells(server):
    r = _call(server.address, "adjust", {"domain": "nav2d", "feedback": "move 3 right", "record": False})
    assert not r.is_error, r.content
    d = r.structured_content
    assert d["unit"] == "cells" and d["asked"]["dx"] == 3.0 and d["asked"]["dy"] == 0.0
    assert d["asked"]["words"] == "3 cells right"
    with NudgeClient(server.address, timeout=60) as typed:
        v = typed.adjust(example_trajectory("nav2d"), "move 3 right", domain="nav2d", verify=True).verification
    assert d["realized"]["dx"] == pytest.approx(CELLS_PER_ARENA_UNIT * v.realized_change[0], abs=1e-3)
    assert d["realized"]["dy"] == pytest.approx(CELLS_PER_ARENA_UNIT * v.realized_change[1], abs=1e-3)
    assert d["passed"] == v.passed and d["verification"]["executed_by"] == "grid-walk"
    assert d["verification"]["actions"] is None  # the grid has no controls


def test_extrapolate_steps_carry_their_lambda_and_verdict(server):
    r = _call(server.address, "extrapolate", {"feedback": "reach higher", "lambdas": [0, 1, 2], "record": False})
    d = r.structured_content
    with NudgeClient(server.address, timeout=60) as typed:
        want = typed.extrapolate(example_trajectory("reacher"), "reach higher", lambdas=[0, 1, 2], verify=True)
    assert [s["lam"] for s in d["steps"]] == [0.0, 1.0, 2.0]
    for got, step in zip(d["steps"], want.steps):
        assert got["passed"] == step.verification.passed
        assert got["realized"]["dy"] == pytest.approx(100.0 * step.verification.realized_change[1], abs=1e-3)
    if any(s["passed"] is False for s in d["steps"]):
        assert any("did not execute as asked" in n for n in d["notes"])


def test_without_verify_nothing_is_claimed(server):
    d = _call(server.address, "adjust", {"feedback": "reach higher", "verify": False, "record": False}).structured_content
    assert d["passed"] is None and d["realized"] is None and d["verification"] is None
    assert any("not executed" in n for n in d["notes"])
