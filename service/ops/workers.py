"""``--workers N``: N server processes on one port, under a supervisor.

Python serves one call at a time per process where it holds the GIL (protobuf, numpy glue, the MuJoCo
loop), so one process uses about one core. The supervisor starts N copies of ``python -m service`` with
``--workers 1 --reuse-port``: each binds the same port with SO_REUSEPORT and the kernel spreads new
connections over them; each loads its own models and simulator. Compared with one process of N threads it
scales with cores; compared with N pods it shares a node's port, image and volume.

Semantics:

* start: ``serving on HOST:PORT`` is printed once every worker has printed its own (each is SERVING);
  a worker that exits before that stops the start (the others are stopped, exit status 1);
* health: a health check on the port is answered by whichever worker accepted the connection, for itself;
  the supervisor keeps the set complete: a worker that exits unexpectedly is restarted (after
  ``RESTART_BACKOFF_S``); more than ``MAX_RESTARTS`` restarts within ``RESTART_WINDOW_S`` stop the
  supervisor with status 1, so that the orchestrator restarts the pod instead of serving degraded forever;
* stop: SIGTERM/SIGINT is forwarded to every worker, which shuts down gracefully (``--grace``); a worker
  still alive ``grace + 5`` s later is killed. Exit status 0. A supervisor that is killed outright takes its
  workers with it (Linux: each gets SIGTERM when its parent dies).
* metrics: with ``--metrics-port``, workers write to a shared directory and the supervisor serves the sum
  (:mod:`service.ops.metrics`).
"""

from __future__ import annotations

import ctypes
import logging
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from collections import deque
from pathlib import Path

from service.config import ServerConfig
from service.ops.placement import WORKER_INDEX_ENV

log = logging.getLogger("service.workers")

MAX_RESTARTS = 5
"""Restarts tolerated within RESTART_WINDOW_S before the supervisor gives up."""
RESTART_WINDOW_S = 60.0
RESTART_BACKOFF_S = 0.5
"""Pause before restarting a worker, so a worker that dies at once does not spin."""
_PR_SET_PDEATHSIG = 1
SUPERVISOR_ENV = "NUDGE_SUPERVISOR_PID"
"""Set in each worker's environment: the supervisor's pid (see :func:`die_with_supervisor`)."""


def die_with_supervisor() -> None:
    """In a worker, at start: get SIGTERM when the supervisor dies, even by SIGKILL (Linux PDEATHSIG), so
    that no worker is left serving the port without one; a supervisor already gone stops the worker now.
    Done by the worker itself rather than between fork and exec (``preexec_fn``): a parent that has loaded
    grpc, as a test process may, must not run code in a forked child."""
    pid = os.environ.get(SUPERVISOR_ENV)
    if not pid:
        return
    try:
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)
    except (OSError, AttributeError):  # not Linux: the supervisor's stop still reaches every worker
        return
    if os.getppid() != int(pid):
        os.kill(os.getpid(), signal.SIGTERM)


def reserve_port(host: str, port: int) -> socket.socket:
    """A socket bound to ``host:port`` with SO_REUSEPORT, not listening: it holds the port number (a free one
    when ``port`` is 0) for the workers, which bind it too, and takes no connections itself."""
    family = socket.AF_INET6 if ":" in host.strip("[]") else socket.AF_INET
    s = socket.socket(family, socket.SOCK_STREAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
    s.bind((host.strip("[]"), port))
    return s


class Worker:
    """One ``python -m service`` child; its stdout is read for the "serving on" line, the rest of its output
    passed through to ours (stderr too: where the supervisor's stderr was redirected, theirs follows)."""

    def __init__(self, index: int, argv: list[str], env: dict[str, str]):
        self.index = index
        self.serving = threading.Event()
        self.proc = subprocess.Popen([sys.executable, "-m", "service", *argv], stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, stdin=subprocess.DEVNULL, env=env, text=True,
                                     bufsize=1)
        self.readers = [threading.Thread(target=self._read, name=f"worker-{index}-stdout", daemon=True),
                        threading.Thread(target=self._relay, name=f"worker-{index}-stderr", daemon=True)]
        for t in self.readers:
            t.start()

    def drain(self, timeout: float = 2.0) -> None:
        """After the process ended: wait until what it printed has been passed on."""
        for t in self.readers:
            t.join(timeout)

    def _read(self) -> None:
        for line in self.proc.stdout:
            if line.startswith("serving on "):
                self.serving.set()
            else:
                sys.stdout.write(line)
                sys.stdout.flush()

    def _relay(self) -> None:
        for line in self.proc.stderr:
            sys.stderr.write(line)
            sys.stderr.flush()


class Supervisor:
    def __init__(self, config: ServerConfig, argv: list[str]):
        self.config = config
        # the command line the workers get: ours, with --workers 1 --reuse-port --port P appended (last wins)
        self.argv = argv
        self.stop_event = threading.Event()
        self.workers: list[Worker] = []
        self.restarts: deque[float] = deque()
        self.metrics_dir: Path | None = None

    def run(self) -> int:
        c = self.config
        try:
            holder = reserve_port(c.host, c.port)
        except OSError as e:
            print(f"error: cannot listen on {c.host}:{c.port}: {e}; is another server running there?",
                  file=sys.stderr, flush=True)
            return 1
        port = holder.getsockname()[1]
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        http = None
        if c.metrics_port:
            self.metrics_dir = Path(tempfile.mkdtemp(prefix="nudge-metrics-"))
            env["PROMETHEUS_MULTIPROC_DIR"] = str(self.metrics_dir)
        self.worker_argv = [*self.argv, "--workers", "1", "--reuse-port", "--port", str(port)]
        self.env = env
        for sig in (signal.SIGTERM, signal.SIGINT):
            signal.signal(sig, lambda signum, frame: self.stop_event.set())
        try:
            self.workers = [self._spawn(i) for i in range(c.workers)]
            if not self._wait_started():
                return 1
            if c.metrics_port:
                from service.ops import metrics

                http = metrics.serve_workers(c, self.metrics_dir)
            print(f"serving on {c.host}:{port} ({c.workers} workers)", flush=True)
            return self._supervise()
        finally:
            self._stop_all()
            holder.close()
            if http is not None:
                http.shutdown()
            if self.metrics_dir is not None:
                shutil.rmtree(self.metrics_dir, ignore_errors=True)

    def _spawn(self, index: int) -> Worker:
        return Worker(index, self.worker_argv, dict(self.env, **{WORKER_INDEX_ENV: str(index)},
                                                    **{SUPERVISOR_ENV: str(os.getpid())}))

    def _wait_started(self) -> bool:
        while not all(w.serving.is_set() for w in self.workers):
            for w in self.workers:
                if w.proc.poll() is not None and not w.serving.is_set():
                    w.drain()
                    print(f"error: worker {w.index} exited with status {w.proc.returncode} before serving",
                          file=sys.stderr, flush=True)
                    return False
            if self.stop_event.wait(0.02):
                return False
        return True

    def _supervise(self) -> int:
        while not self.stop_event.wait(0.2):
            for i, w in enumerate(self.workers):
                if w.proc.poll() is None:
                    continue
                now = time.monotonic()
                while self.restarts and now - self.restarts[0] > RESTART_WINDOW_S:
                    self.restarts.popleft()
                if len(self.restarts) >= MAX_RESTARTS:
                    log.error("worker %d exited with status %s; %d restarts within %.0f s already: giving up",
                              i, w.proc.returncode, len(self.restarts), RESTART_WINDOW_S)
                    return 1
                log.warning("worker %d (pid %d) exited with status %s; restarting it", i, w.proc.pid,
                            w.proc.returncode)
                self._forget(w)
                if self.stop_event.wait(RESTART_BACKOFF_S):
                    return 0
                self.restarts.append(now)
                self.workers[i] = self._spawn(i)
        return 0

    def _forget(self, w: Worker) -> None:
        if self.metrics_dir is not None:
            from prometheus_client import multiprocess

            multiprocess.mark_process_dead(w.proc.pid, str(self.metrics_dir))

    def _stop_all(self) -> None:
        alive = [w for w in self.workers if w.proc.poll() is None]
        for w in alive:
            w.proc.send_signal(signal.SIGTERM)
        deadline = time.monotonic() + self.config.grace_s + 5.0
        for w in alive:
            try:
                w.proc.wait(max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                log.error("worker %d did not stop within %.1f s; killing it", w.index, self.config.grace_s + 5)
                w.proc.kill()
                w.proc.wait()
        for w in alive:
            w.drain()
