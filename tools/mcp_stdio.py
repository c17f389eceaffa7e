"""One MCP session over a child's stdin/stdout, spoken as raw JSON-RPC (one JSON object per line, as the
MCP stdio transport defines it) so every message is kept exactly as it crossed the pipe.

    with StdioSession([sys.executable, "-m", "clients.mcp", "--target", target]) as s:
        s.initialize()
        s.request("tools/list")
        s.exchanges   # [(request, response), ...] as sent and received

The SDK's client (``mcp.ClientSession``) is what the tests use; this one is for transcripts.
"""

from __future__ import annotations

import json
import queue
import subprocess
import threading
from pathlib import Path

PROTOCOL_VERSION = "2025-11-25"
"""The handshake version the transcript asks for (the SDK server answers with the one it agrees to)."""


class SessionError(RuntimeError):
    """The child exited, or did not answer a request in time; the message ends with its stderr."""


class StdioSession:
    def __init__(self, command: list[str], *, cwd: str | Path | None = None, env: dict | None = None,
                 timeout: float = 120.0, stderr: Path | None = None):
        self.command = command
        self.cwd = cwd
        self.env = env
        # seconds one request may wait for its response
        self.timeout = timeout
        self.stderr_path = stderr
        self.exchanges: list[tuple[dict, dict | None]] = []
        self._next_id = 1
        self._lines: queue.Queue[str | None] = queue.Queue()

    def __enter__(self) -> "StdioSession":
        err = open(self.stderr_path, "wb") if self.stderr_path else subprocess.DEVNULL
        self.proc = subprocess.Popen(self.command, cwd=self.cwd, env=self.env, stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, stderr=err, text=True, bufsize=1)
        threading.Thread(target=self._read, daemon=True).start()
        return self

    def __exit__(self, *exc) -> None:
        self.proc.stdin.close()  # the stdio transport ends when its input does
        try:
            self.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()

    def _read(self) -> None:
        for line in self.proc.stdout:
            self._lines.put(line)
        self._lines.put(None)

    def _send(self, message: dict) -> None:
        self.proc.stdin.write(json.dumps(message) + "\n")
        self.proc.stdin.flush()

    def notify(self, method: str, params: dict | None = None) -> None:
        message = {"jsonrpc": "2.0", "method": method, **({"params": params} if params is not None else {})}
        self._send(message)
        self.exchanges.append((message, None))

    def request(self, method: str, params: dict | None = None) -> dict:
        """Send one request; returns its response (a result or an error), skipping the server's notifications."""
        message = {"jsonrpc": "2.0", "id": self._next_id, "method": method,
                   **({"params": params} if params is not None else {})}
        self._next_id += 1
        self._send(message)
        while True:
            try:
                line = self._lines.get(timeout=self.timeout)
            except queue.Empty:
                raise SessionError(f"no answer to {method} within {self.timeout:g} s{self._tail()}") from None
            if line is None:
                raise SessionError(f"the server exited ({self.proc.poll()}) before answering {method}{self._tail()}")
            reply = json.loads(line)
            if reply.get("id") == message["id"]:
                self.exchanges.append((message, reply))
                return reply

    def initialize(self, client: str = "nudge-transcript") -> dict:
        reply = self.request("initialize", {"protocolVersion": PROTOCOL_VERSION, "capabilities": {},
                                            "clientInfo": {"name": client, "version": "1"}})
        self.notify("notifications/initialized")
        return reply

    def _tail(self) -> str:
        if not self.stderr_path:
            return ""
        return "\n" + "\n".join(Path(self.stderr_path).read_text(errors="replace").splitlines()[-15:])
