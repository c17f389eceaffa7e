"""The MCP server's options: where the nudge service is and how to reach it (the CLI's own options and
environment variables), and how this server is reached (stdio, or streamable HTTP on a loopback port)."""

from __future__ import annotations

import ipaddress
import os
from dataclasses import dataclass

from clients.cli import CliConfig, open_client
from clients.client import DEFAULT_TARGET, NudgeClient

LOOPBACK_NAMES = ("localhost",)


def _env(name: str) -> str | None:
    return os.environ.get(name) or None


@dataclass(frozen=True)
class McpConfig:
    """Every option of ``python -m clients.mcp``; each flag's default is its ``NUDGE_*`` variable."""

    # the nudge service: host:port, dns:///host:port or ipv4:a:p,b:p (as the CLI); env NUDGE_TARGET
    target: str = _env("NUDGE_TARGET") or DEFAULT_TARGET
    # seconds each gRPC call may take; a verified sized ask runs a search, so more than the CLI's 10
    timeout: float = 30.0
    # extra attempts while the service is UNAVAILABLE
    retries: int = 3
    # PEM root certificates (TLS), client certificate and key (mutual TLS); env NUDGE_TLS_CA, NUDGE_TLS_CERT,
    # NUDGE_TLS_KEY
    tls_ca: str | None = _env("NUDGE_TLS_CA")
    tls_cert: str | None = _env("NUDGE_TLS_CERT")
    tls_key: str | None = _env("NUDGE_TLS_KEY")
    # file holding the bearer token; env NUDGE_TOKEN_FILE, else the token itself in NUDGE_TOKEN (as the CLI)
    token_file: str | None = _env("NUDGE_TOKEN_FILE")
    # None: speak MCP on stdin/stdout; a port: streamable HTTP at http://HOST:PORT/mcp
    http: int | None = None
    # the HTTP listener's address; loopback unless named otherwise, since the tools act with this
    # server's credentials for whoever can reach it
    host: str = "127.0.0.1"
    # arrays with at most this many numbers come inline in a tool's answer; larger ones as a resource
    inline_values: int = 4096
    # how many large arrays stay readable as resources (the oldest is dropped first)
    stored_arrays: int = 64
    # the largest recording a resource read fetches from the service, in bytes
    max_recording_bytes: int = 64 * 1024 * 1024

    def validate(self) -> "McpConfig":
        problems = []
        try:
            self.connection()
        except ValueError as e:
            problems.append(str(e))
        if self.http is not None and not 0 < self.http < 65536:
            problems.append(f"--http is {self.http}; expected a TCP port 1..65535")
        if self.inline_values < 0:
            problems.append(f"--inline-values is {self.inline_values}; expected 0 or more")
        if self.stored_arrays < 1:
            problems.append(f"--stored-arrays is {self.stored_arrays}; expected 1 or more")
        if self.max_recording_bytes < 1:
            problems.append(f"--max-recording-bytes is {self.max_recording_bytes}; expected 1 or more")
        if problems:
            raise ValueError("; ".join(problems))
        return self

    @property
    def loopback(self) -> bool:
        if self.host in LOOPBACK_NAMES:
            return True
        try:
            return ipaddress.ip_address(self.host).is_loopback
        except ValueError:
            return False

    def connection(self) -> CliConfig:
        """The CLI's view of the same connection (checked there: one place says what a valid one is)."""
        return CliConfig(target=self.target, timeout=self.timeout, retries=self.retries, tls_ca=self.tls_ca,
                         tls_cert=self.tls_cert, tls_key=self.tls_key, token_file=self.token_file).validate()

    def client(self) -> NudgeClient:
        return open_client(self.connection())
