"""The MCP server: the tools and resources over one client, on stdio or on streamable HTTP.

Over stdio, stdout carries only the protocol; every log line goes to stderr.
"""

from __future__ import annotations

import logging

import anyio
from mcp.server.mcpserver import MCPServer

from clients.mcp import descriptions
from clients.mcp.arrays import ArrayStore
from clients.mcp.config import McpConfig
from clients.mcp.resources import Resources
from clients.mcp.tools import NudgeTools

log = logging.getLogger("clients.mcp")

INSTRUCTIONS = (
    "nudge changes a robot's behaviour by language feedback and checks the change by executing it. Call "
    "`info` once, then `adjust` a trajectory (the built-in \"example\" works) with feedback text or a sized "
    "`ask` in the domain's unit; `describe` says how two trajectories differ; `extrapolate` scales a "
    "feedback. " + descriptions.UNITS
)


def build(cfg: McpConfig, client=None) -> MCPServer:
    """The MCP server over ``client`` (default: the one ``cfg`` describes)."""
    client = client if client is not None else cfg.client()
    arrays = ArrayStore(cfg.inline_values, cfg.stored_arrays)
    server = MCPServer("nudge", title="nudge: language feedback for robot behaviour", instructions=INSTRUCTIONS,
                       version=_version(), log_level="WARNING")
    NudgeTools(client, arrays).register(server)
    Resources(client, arrays, cfg.max_recording_bytes).register(server)
    return server


def serve(cfg: McpConfig) -> None:
    """Run until the client goes away (stdio: stdin closes) or the process is stopped (HTTP)."""
    server = build(cfg)
    if cfg.http is None:
        anyio.run(server.run_stdio_async)
        return
    if not cfg.loopback:
        log.warning("listening on %s: anyone who can reach it calls the service with this server's credentials",
                    cfg.host)
    log.warning("nudge MCP server on http://%s:%d/mcp (service %s)", cfg.host, cfg.http, cfg.target)
    anyio.run(lambda: server.run_streamable_http_async(host=cfg.host, port=cfg.http))


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("nudge")
    except PackageNotFoundError:
        return ""
