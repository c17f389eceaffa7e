"""A call that did not go through -> an MCP tool error (``isError``) the agent can act on.

The text is the service's own message after its gRPC code name (what the CLI prints), then one sentence
on what to do next. Nothing else crosses: a bug in this server is the SDK's fixed "Error executing tool"
line, with the traceback in this server's log on stderr.
"""

from __future__ import annotations

import grpc
from mcp.types import CallToolResult, TextContent

from clients.cli import error_line
from clients.client import NudgeClientError

NEXT = {
    grpc.StatusCode.INVALID_ARGUMENT: "The service refused the request as sent: change what the message names "
                                      "(for feedback, use the words from `info`, or send `ask` in the domain's "
                                      "unit instead of text) and call again.",
    grpc.StatusCode.FAILED_PRECONDITION: "The request is well formed but cannot be served as it stands: read "
                                         "the message, then change the request.",
    grpc.StatusCode.OUT_OF_RANGE: "A value is outside what the service accepts (`info` lists the ranges).",
    grpc.StatusCode.NOT_FOUND: "Nothing by that name on the service: use a name an answer gave you.",
    grpc.StatusCode.RESOURCE_EXHAUSTED: "The service is at capacity or the request is too large: send less, "
                                        "or wait and call again.",
    grpc.StatusCode.UNAVAILABLE: "The service is not available right now: wait a few seconds and call again.",
    grpc.StatusCode.DEADLINE_EXCEEDED: "The call took longer than this server's deadline (--timeout): call again, "
                                       "or ask for less (fewer λ values, no verification).",
    grpc.StatusCode.UNAUTHENTICATED: "This MCP server's token was refused: its operator must set NUDGE_TOKEN "
                                     "(or --token-file) to one the service accepts.",
    grpc.StatusCode.PERMISSION_DENIED: "This MCP server's credentials may not make this call.",
}


def tool_error(text: str) -> CallToolResult:
    return CallToolResult(content=[TextContent(type="text", text=text)], is_error=True)


def refused(e: NudgeClientError) -> CallToolResult:
    """A failed gRPC call: ``CODE: the service's message`` and what to do next."""
    line = error_line(e, e.target)
    advice = "" if e.unreachable else NEXT.get(e.code, "")
    return tool_error(f"{line}\n{advice}".rstrip())


def invalid(message: str) -> CallToolResult:
    """Arguments this server refuses before calling (both feedback and ask, an unknown example, ...)."""
    return tool_error(f"INVALID_ARGUMENT: {message}\n{NEXT[grpc.StatusCode.INVALID_ARGUMENT]}")
