"""Shared fixtures: tiny trained artifacts (built once per session) and real server processes.

A server runs as ``python -m service`` in its own process on a free 127.0.0.1 port; fixtures wait on the
standard health service, never on sleeps, and stop it with SIGTERM afterwards.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from clients.serverproc import free_port

REPO = Path(__file__).resolve().parents[1]
START_TIMEOUT_S = 60.0
"""Generous: the suite runs on a busy 2-core machine; a healthy start takes well under a second."""


@pytest.fixture(scope="session")
def artifacts(tmp_path_factory) -> Path:
    """Tiny models of both domains, trained by the real pipeline into a temporary directory."""
    from training.pipeline import build_artifacts

    out = tmp_path_factory.mktemp("artifacts")
    build_artifacts(out, domains=("reacher", "nav2d"), preset="tiny", seed=0)
    return out


class ServerProcess:
    """``python -m service`` in a subprocess; its stdout and stderr go to files beside ``workdir``."""

    def __init__(self, artifacts: Path, workdir: Path, *args: str):
        workdir.mkdir(parents=True, exist_ok=True)
        self.port = free_port()
        self.address = f"127.0.0.1:{self.port}"
        self.recordings = workdir / "recordings"
        self.stdout_path, self.stderr_path = workdir / "server.out", workdir / "server.err"
        cmd = [sys.executable, "-m", "service", "--port", str(self.port), "--artifacts", str(artifacts),
               "--recordings", str(self.recordings), *args]
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        with open(self.stdout_path, "wb") as out, open(self.stderr_path, "wb") as err:
            self.proc = subprocess.Popen(cmd, cwd=REPO, stdout=out, stderr=err, env=env)
        self._channel = None

    @property
    def stdout(self) -> str:
        return self.stdout_path.read_text()

    @property
    def stderr(self) -> str:
        return self.stderr_path.read_text()

    def channel(self):
        import grpc

        if self._channel is None:
            # redial quickly while the server starts: the default reconnect backoff is a whole second
            self._channel = grpc.insecure_channel(self.address, options=[
                ("grpc.initial_reconnect_backoff_ms", 10), ("grpc.min_reconnect_backoff_ms", 10),
                ("grpc.max_reconnect_backoff_ms", 50)])
        return self._channel

    def health(self, service: str = "", timeout: float = 2.0) -> str:
        """The health status name (SERVING, NOT_SERVING, ...) or UNAVAILABLE when nothing answers."""
        import grpc
        from grpc_health.v1 import health_pb2, health_pb2_grpc

        try:
            r = health_pb2_grpc.HealthStub(self.channel()).Check(health_pb2.HealthCheckRequest(service=service),
                                                                 timeout=timeout)
        except grpc.RpcError as e:
            return e.code().name
        return health_pb2.HealthCheckResponse.ServingStatus.Name(r.status)

    def wait_serving(self, timeout: float = START_TIMEOUT_S) -> "ServerProcess":
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"server exited with {self.proc.returncode} before serving:\n{self.stderr}")
            if self.health(timeout=0.5) == "SERVING":
                return self
            time.sleep(0.02)
        raise RuntimeError(f"server not SERVING after {timeout} s:\n{self.stderr}")

    def stop(self, sig: int = signal.SIGTERM, timeout: float = 30.0) -> int:
        if self._channel is not None:
            self._channel.close()
            self._channel = None
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        return self.proc.returncode


@pytest.fixture(scope="session")
def start_server(tmp_path_factory):
    """Factory: ``start_server(artifacts, *flags)`` -> a SERVING ServerProcess, stopped at session end."""
    started: list[ServerProcess] = []

    def start(artifacts: Path, *args: str, wait: bool = True) -> ServerProcess:
        server = ServerProcess(artifacts, tmp_path_factory.mktemp("server"), *args)
        started.append(server)
        return server.wait_serving() if wait else server

    yield start
    for server in started:
        server.stop()


@pytest.fixture(scope="session")
def server(artifacts, start_server) -> ServerProcess:
    """One server over the session's artifacts, shared by every test that only makes calls."""
    return start_server(artifacts)
