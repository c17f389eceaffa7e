"""Driving ``python -m clients.mcp`` in tests through the MCP SDK's own clients: stdio (the process as an
MCP client spawns it) and streamable HTTP."""

from __future__ import annotations

import contextlib
import sys
from pathlib import Path
from typing import AsyncIterator

from mcp import ClientSession, StdioServerParameters, stdio_client

REPO = Path(__file__).resolve().parents[2]
READ_TIMEOUT_S = 60.0
"""Per-request wait of the tests' MCP sessions: generous on a busy 2-core machine."""


def mcp_command(target: str | None, *flags: str, env: dict | None = None) -> StdioServerParameters:
    """The command an MCP client configuration names: this checkout's ``python -m clients.mcp`` (``target``
    None: none on the command line), with only ``env`` beyond the SDK's default environment."""
    args = ["-m", "clients.mcp", *(("--target", target) if target else ()), *flags]
    return StdioServerParameters(command=sys.executable, args=args, cwd=str(REPO), env={"PYTHONUNBUFFERED": "1", **(env or {})})


@contextlib.asynccontextmanager
async def stdio_session(target: str | None, *flags: str, env: dict | None = None,
                        errlog=sys.stderr) -> AsyncIterator[ClientSession]:
    """An initialized MCP session with a ``python -m clients.mcp`` child over its stdin/stdout."""
    async with stdio_client(mcp_command(target, *flags, env=env), errlog=errlog) as (read, write):
        async with ClientSession(read, write, read_timeout_seconds=READ_TIMEOUT_S) as session:
            await session.initialize()
            yield session
