"""Run ``python -m service`` as a child process on a free loopback port and wait until it is SERVING.

The one server process of the repository: ``tools/bench.py`` times its start, the tests' fixtures
(``tests/conftest.py``) serve from it, and scripts can use it:

    with ServerProcess(artifacts="artifacts", recordings=tmp) as server:
        NudgeClient(server.target).info()
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import grpc
from grpc_health.v1 import health_pb2, health_pb2_grpc

ROOT = Path(__file__).resolve().parents[1]
SERVING = health_pb2.HealthCheckResponse.SERVING
FAST_REDIAL = [("grpc.initial_reconnect_backoff_ms", 5), ("grpc.min_reconnect_backoff_ms", 5),
               ("grpc.max_reconnect_backoff_ms", 20)]
"""Channel options: the default reconnect backoff (1 s) would dominate a sub-second start."""


class ServerStartError(RuntimeError):
    """The server exited, or did not become SERVING in time; the message ends with its log."""


def free_port(host: str = "127.0.0.1") -> int:
    """A port nobody listens on right now (the OS picks it; tiny race until the server binds it)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((host, 0))
        return s.getsockname()[1]


def open_channel(target: str, credentials: grpc.ChannelCredentials | None = None) -> grpc.Channel:
    """A fast-redialling channel: plaintext, or TLS with ``credentials``."""
    if credentials is None:
        return grpc.insecure_channel(target, options=FAST_REDIAL)
    return grpc.secure_channel(target, credentials, options=FAST_REDIAL)


def wait_serving(target: str, timeout: float = 30.0, poll: float = 0.01, proc: subprocess.Popen | None = None,
                 log: Path | None = None, credentials: grpc.ChannelCredentials | None = None) -> float:
    """Poll grpc.health.v1 at ``target`` until SERVING; returns the monotonic time it was first seen.

    Every ``poll`` seconds: often enough to time a sub-second start to about 1%, rarely enough not to take
    the CPU from a server that is loading on a 2-core machine."""
    deadline = time.monotonic() + timeout
    with open_channel(target, credentials) as channel:
        stub = health_pb2_grpc.HealthStub(channel)
        while True:
            try:
                if stub.Check(health_pb2.HealthCheckRequest(), timeout=0.25).status == SERVING:
                    return time.monotonic()
            except grpc.RpcError:
                pass  # not listening yet (UNAVAILABLE) or slow to answer: poll again
            if proc is not None and proc.poll() is not None:
                raise ServerStartError(f"the server exited with status {proc.returncode} before SERVING"
                                       + _tail(log))
            if time.monotonic() > deadline:
                raise ServerStartError(f"the server at {target} was not SERVING after {timeout:.0f} s" + _tail(log))
            time.sleep(poll)


def _tail(log: Path | None, lines: int = 15) -> str:
    if log is None or not log.is_file():
        return ""
    return "; its log ends:\n" + "\n".join(log.read_text(errors="replace").splitlines()[-lines:])


class ServerProcess:
    """One ``python -m service`` child. ``start()`` returns the seconds from spawn to SERVING."""

    def __init__(self, artifacts: str | Path = "artifacts", recordings: str | Path | None = None, *,
                 python: str = sys.executable, extra_args: tuple[str, ...] = (), start_timeout: float = 60.0,
                 credentials: grpc.ChannelCredentials | None = None, env: dict | None = None,
                 workers: int | None = 1, root: str | Path = ROOT, module: str = "service"):
        """``recordings`` None: a temporary directory, removed by :meth:`close`. ``credentials``: how to reach
        a TLS server (its CA, and a client certificate for mutual TLS). ``env``: extra environment.
        ``workers``: the server's --workers (1 here, not the server's default of one per core: tests and
        benchmarks ask for more explicitly; None passes no --workers, for a server from before the flag);
        ``extra_args`` come after it and win. ``root``: the checkout whose ``service`` package runs
        (benchmarks compare another one)."""
        self.credentials = credentials
        self.env = dict(env or {})
        self.workers = workers
        self.root = Path(root)
        # what runs as `python -m MODULE` (tools.bare_echo: the benchmarks' floor)
        self.module = module
        self.artifacts = Path(artifacts).resolve()
        self._tmp = None if recordings is not None else tempfile.TemporaryDirectory(prefix="nudge-rec-")
        self.recordings = Path(recordings if recordings is not None else self._tmp.name).resolve()
        self.python = python
        self.extra_args = tuple(extra_args)
        self.start_timeout = start_timeout
        self.port = 0
        self.proc: subprocess.Popen | None = None
        self._channel: grpc.Channel | None = None
        fd, log = tempfile.mkstemp(prefix="nudge-server-", suffix=".log")
        os.close(fd)
        # the child's stdout and stderr, read back when it fails to start
        self.log = Path(log)

    @property
    def target(self) -> str:
        return f"127.0.0.1:{self.port}"

    address = target

    @property
    def output(self) -> str:
        """What the child has printed so far (stdout and stderr together)."""
        return self.log.read_text(errors="replace")

    def channel(self) -> grpc.Channel:
        """One channel to the server, kept until :meth:`stop`; it redials quickly while the server starts."""
        if self._channel is None:
            self._channel = open_channel(self.target, self.credentials)
        return self._channel

    def health(self, service: str = "", timeout: float = 2.0) -> str:
        """The health status name (SERVING, NOT_SERVING, ...), or the error code's name when none answers."""
        try:
            r = health_pb2_grpc.HealthStub(self.channel()).Check(health_pb2.HealthCheckRequest(service=service),
                                                                 timeout=timeout)
        except grpc.RpcError as e:
            return e.code().name
        return health_pb2.HealthCheckResponse.ServingStatus.Name(r.status)

    def start(self) -> float:
        if self.proc is not None and self.proc.poll() is None:
            # a second start would orphan the first process (it kept running after the benchmark exited)
            raise RuntimeError(f"this ServerProcess already runs (pid {self.proc.pid}); stop() it first")
        self.port = free_port()
        cmd = [self.python, "-m", self.module, "--port", str(self.port), "--artifacts", str(self.artifacts),
               "--recordings", str(self.recordings),
               *(() if self.workers is None else ("--workers", str(self.workers))), *self.extra_args]
        env = dict(os.environ, PYTHONUNBUFFERED="1", **self.env)
        with open(self.log, "wb") as out:
            t0 = time.monotonic()
            self.proc = subprocess.Popen(cmd, cwd=self.root, stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                         env=env)
        try:
            t1 = wait_serving(self.target, self.start_timeout, proc=self.proc, log=self.log,
                              credentials=self.credentials)
        except BaseException:
            self.stop()
            raise
        return t1 - t0

    def stop(self, sig: int = signal.SIGTERM, timeout: float = 30.0) -> int | None:
        """``sig`` (SIGTERM: graceful, calls in flight finish), SIGKILL if it lingers; returns the exit status."""
        if self._channel is not None:
            self._channel.close()
            self._channel = None
        p, self.proc = self.proc, None
        if p is None:
            return None
        if p.poll() is None:
            p.send_signal(sig)
            try:
                p.wait(timeout)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        return p.returncode

    def close(self) -> None:
        self.stop()
        self.log.unlink(missing_ok=True)
        if self._tmp is not None:
            self._tmp.cleanup()

    def __enter__(self) -> "ServerProcess":
        self.start()
        return self

    def __exit__(self, *exc) -> None:
        self.close()
