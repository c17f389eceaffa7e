"""How the MCP server is reached and how it reaches the service: streamable HTTP on a loopback port (the
SDK's HTTP client), the service's bearer token from NUDGE_TOKEN, the target from NUDGE_TARGET, a service
nobody runs, and options refused with the values given."""

from __future__ import annotations

import socket
import subprocess
import sys
import time

import anyio
import pytest
from mcp import Client

from clients.mcp.config import McpConfig
from clients.mcp.server import build
from tests.support.mcp_session import REPO, stdio_session
from tools.server_process import free_port

TOKEN = "mcp-test-token"


def _wait_listening(port: int, proc: subprocess.Popen, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise AssertionError(f"the MCP server exited {proc.returncode}: {proc.stderr.read()}")
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.05)
    raise AssertionError(f"nothing listened on 127.0.0.1:{port} within {timeout:g} s")


def test_streamable_http_on_a_loopback_port(server):
    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "clients.mcp", "--target", server.address, "--http", str(port)],
                            cwd=REPO, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    try:
        _wait_listening(port, proc)

        async def main():
            async with Client(f"http://127.0.0.1:{port}/mcp") as c:
                names = {t.name for t in (await c.list_tools()).tools}
                return names, await c.call_tool("info", {})
        names, info = anyio.run(main)
    finally:
        proc.terminate()
        proc.wait(timeout=30)
    assert names == {"info", "adjust", "adjust_turn", "describe", "extrapolate"}
    assert not info.is_error and {d["name"] for d in info.structured_content["domains"]} == {"reacher", "nav2d"}
    assert {d["unit"] for d in info.structured_content["domains"]} == {"cm", "cells"}


@pytest.fixture(scope="module")
def token_server(artifacts, start_server, tmp_path_factory):
    path = tmp_path_factory.mktemp("token") / "token"
    path.write_text(TOKEN + "\n")
    return start_server(artifacts, "--token-file", str(path))


def test_the_token_and_target_come_from_the_environment(token_server):
    """No --target and no --token-file: NUDGE_TARGET and NUDGE_TOKEN, as the CLI reads them."""
    async def main():
        async with stdio_session(None, env={"NUDGE_TARGET": token_server.address, "NUDGE_TOKEN": TOKEN}) as s:
            return await s.call_tool("info", {})
    r = anyio.run(main)
    assert not r.is_error, r.content


def test_a_missing_token_is_a_tool_error_saying_what_to_set(token_server, monkeypatch):
    monkeypatch.delenv("NUDGE_TOKEN", raising=False)

    async def main():
        async with Client(build(McpConfig(target=token_server.address, token_file=None))) as c:
            return await c.call_tool("info", {})
    r = anyio.run(main)
    assert r.is_error and r.content[0].text.startswith("UNAUTHENTICATED: ") and "NUDGE_TOKEN" in r.content[0].text


def test_a_service_nobody_runs_is_a_tool_error_not_a_hang():
    target = f"127.0.0.1:{free_port()}"

    async def main():
        async with Client(build(McpConfig(target=target, timeout=5, retries=0))) as c:
            return await c.call_tool("adjust", {"feedback": "reach higher"})
    r = anyio.run(main)
    assert r.is_error and r.content[0].text.startswith(f"cannot reach the nudge server at {target}")


@pytest.mark.parametrize("options, message", [
    ({"http": 0}, "--http is 0; expected a TCP port 1..65535"),
    ({"target": "nowhere"}, "--target is 'nowhere'; expected host:port"),
    ({"tls_cert": "c.pem"}, "--tls-cert and --tls-key go together"),
    ({"inline_values": -1}, "--inline-values is -1; expected 0 or more"),
])
def test_options_are_refused_with_the_values_given(options, message):
    with pytest.raises(ValueError, match=message):
        McpConfig(**options).validate()


def test_the_command_line_refuses_a_bad_option_with_its_value():
    r = subprocess.run([sys.executable, "-m", "clients.mcp", "--http", "70000"], cwd=REPO, capture_output=True,
                       text=True, timeout=60, stdin=subprocess.DEVNULL)
    assert r.returncode == 2 and "--http is 70000" in r.stderr and "Traceback" not in r.stderr
