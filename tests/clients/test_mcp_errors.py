"""What an agent sees when a call does not go through: the service's code and message with what to do
next, the unreachable-service line the CLI prints, and for a bug in this server only the SDK's fixed line
(the exception's own text stays in the log)."""

from __future__ import annotations

import anyio
import grpc
from mcp import Client

from clients.client import NudgeClientError
from clients.mcp.config import McpConfig
from clients.mcp.errors import refused
from clients.mcp.server import build


def test_a_refusal_carries_the_code_the_message_and_what_to_do():
    r = refused(NudgeClientError(grpc.StatusCode.INVALID_ARGUMENT, "trajectory: expected 51 states, got 3",
                                 target="127.0.0.1:1"))
    first, advice = r.content[0].text.split("\n")
    assert r.is_error and first == "INVALID_ARGUMENT: trajectory: expected 51 states, got 3"
    assert "call again" in advice


def test_an_unreachable_service_says_so_without_advice_about_the_request():
    r = refused(NudgeClientError(grpc.StatusCode.UNAVAILABLE, "failed to connect to all addresses",
                                 target="127.0.0.1:1"))
    assert r.content[0].text.startswith("cannot reach the nudge server at 127.0.0.1:1")


class _Broken:
    """A client whose every call fails the way a bug would."""

    def adjust(self, *args, **kwargs):
        raise RuntimeError("secret internal state 0xdeadbeef")


def test_a_bug_here_is_the_sdks_fixed_line_not_the_exceptions_text():
    async def main():
        async with Client(build(McpConfig(), client=_Broken())) as c:
            return await c.call_tool("adjust", {"feedback": "reach higher"})
    r = anyio.run(main)
    assert r.is_error and r.content[0].text == "Error executing tool adjust"
