"""Large arrays leave the answer: past --inline-values numbers a trajectory comes as a nudge://arrays/ID
resource holding the same numbers, every number the float32 the service sent."""

from __future__ import annotations

import json

import anyio
import numpy as np
import pytest
from mcp import Client
from mcp.shared.exceptions import MCPError

from clients.client import NudgeClient
from clients.examples import example_trajectory
from clients.mcp.config import McpConfig
from clients.mcp.server import build

ARGS = {"trajectory": "example", "feedback": "move right", "record": False}


def test_a_large_trajectory_is_a_resource_with_the_same_numbers(server):
    async def main():
        async with Client(build(McpConfig(target=server.address, timeout=60, inline_values=10))) as c:
            d = (await c.call_tool("adjust", ARGS)).structured_content
            read = await c.read_resource(d["trajectory"]["uri"])
            with pytest.raises(MCPError) as gone:
                await c.read_resource("nudge://arrays/0123456789abcdef")
            return d, read, gone.value
    d, read, gone = anyio.run(main)
    shape = list(example_trajectory("reacher").shape)
    assert d["trajectory"]["values"] is None and d["trajectory"]["shape"] == shape
    assert d["trajectory"]["uri"].startswith("nudge://arrays/")
    (contents,) = read.contents
    served = json.loads(contents.text)
    with NudgeClient(server.address, timeout=60) as typed:
        want = typed.adjust(example_trajectory("reacher"), "move right", verify=True).trajectory
    assert served["shape"] == shape
    # the shortest decimals read back as exactly the service's float32 values
    assert np.array_equal(np.asarray(served["values"], np.float32), want)
    assert "is not held here" in str(gone)


def test_small_arrays_stay_inline(server):
    async def main():
        async with Client(build(McpConfig(target=server.address, timeout=60))) as c:
            return (await c.call_tool("adjust", ARGS)).structured_content
    d = anyio.run(main)
    assert d["trajectory"]["uri"] is None
    assert np.asarray(d["trajectory"]["values"]).shape == example_trajectory("reacher").shape
