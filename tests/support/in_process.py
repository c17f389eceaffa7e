"""A real ``service.server.Server`` in the test's own process, on a free port: for tests whose subject is
a call's answer rather than the server process (no interpreter start, no model load in a child)."""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Iterator

import grpc

from service.config import ServerConfig
from service.server import Server


class InProcessServer:
    """What the tests read of a server: its address, a channel, its recordings directory."""

    def __init__(self, server: Server, recordings: Path):
        self.server = server
        self.address = server.address
        self.recordings = Path(recordings)
        self._channel = grpc.insecure_channel(self.address)

    def channel(self) -> grpc.Channel:
        return self._channel


@contextlib.contextmanager
def serving(artifacts: Path, recordings: Path, *, record_all: bool = False) -> Iterator[InProcessServer]:
    """Start a Server on 127.0.0.1:0 over ``artifacts``; stopped (no grace) on exit."""
    server = Server(ServerConfig(port=0, artifacts=artifacts, recordings=recordings, record_all=record_all,
                                 log_calls=False)).start()
    running = InProcessServer(server, recordings)
    try:
        yield running
    finally:
        running.channel().close()
        server.stop(0)
