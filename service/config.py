"""The server's configuration: one dataclass, every field documented and checked.

Every field is a flag of ``python -m service`` (:mod:`service.__main__`) and, through
:func:`service.envflags.apply_env`, also readable from the environment as ``NUDGE_<FLAG_IN_UPPER_SNAKE>``
(``--max-connection-age-s`` -> ``NUDGE_MAX_CONNECTION_AGE_S``): containers configure it either way.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path


def available_cores() -> int:
    """CPUs this process may use: its affinity mask, capped by a cgroup v2 CPU quota (a container's
    ``resources.limits.cpu``), at least 1. ``os.cpu_count()`` counts the host's CPUs, which a container
    limited to 2 of 64 would wrongly take as 64 workers."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    try:
        quota, period = Path("/sys/fs/cgroup/cpu.max").read_text().split()[:2]
        if quota != "max":
            cores = min(cores, max(1, int(int(quota) // int(period))))
    except (OSError, ValueError):
        pass  # no cgroup v2 quota visible: the affinity mask is the answer
    return max(1, cores)


@dataclass
class ServerConfig:
    # interface to listen on; loopback by default, nothing else can reach it
    host: str = "127.0.0.1"
    # TCP port; 0 picks a free one (the "serving on HOST:PORT" line names it)
    port: int = 50051
    # the training pipeline's output: one directory per domain holding manifest.json and the ONNX graphs
    artifacts: Path = Path("artifacts")
    # where Rerun .rrd files are written (clients never choose a path); created when missing
    recordings: Path = Path("recordings")
    # record every Adjust, Describe and Extrapolate call, not only those that ask for it
    record_all: bool = False
    # threads answering calls in each worker process; the graphs are tiny and hold the GIL briefly, so about
    # one per core suffices
    threads: int = max(2, os.cpu_count() or 1)
    # worker processes serving the one port (SO_REUSEPORT), each with its own models and simulator; more
    # than 1 starts a supervisor (service.workers). Default: the cores available to this process
    workers: int = available_cores()
    # largest request or response accepted; bigger ones fail with RESOURCE_EXHAUSTED
    max_message_bytes: int = 4 * 1024 * 1024
    # most trajectories one batched Encode, Adjust, Describe or Extrapolate call may carry (Info reports it)
    max_batch: int = 64
    # on SIGTERM/SIGINT, seconds that calls in flight get to finish before they are cancelled
    grace_s: float = 5.0
    # one log line per call (method, domain, status code, latency), written off the serving threads
    log_calls: bool = True
    # Prometheus /metrics on this HTTP port of `host` (0 = off); with several workers the supervisor serves
    # all workers' metrics summed
    metrics_port: int = 0
    # seconds after which the server asks a client connection to go away (GOAWAY), so that long-lived
    # clients re-resolve and spread over new replicas; 0 = never
    max_connection_age_s: float = 300.0
    # share the port with sibling processes (SO_REUSEPORT); set by the supervisor for its workers only, so that
    # a second server started by mistake on a taken port fails instead of silently sharing it
    reuse_port: bool = False

    def validate(self) -> "ServerConfig":
        problems = []
        if not self.host:
            problems.append("host is empty; expected an address such as 127.0.0.1")
        if not 0 <= self.port <= 65535:
            problems.append(f"port is {self.port}; expected 0..65535 (0 = any free port)")
        if not 1 <= self.threads <= 256:
            problems.append(f"threads is {self.threads}; expected 1..256")
        if not 1 <= self.workers <= 64:
            problems.append(f"workers is {self.workers}; expected 1..64 processes")
        if not 1024 <= self.max_message_bytes <= 2**31 - 1:
            problems.append(f"max_message_bytes is {self.max_message_bytes}; expected 1024..{2**31 - 1}")
        if not 1 <= self.max_batch <= 4096:
            problems.append(f"max_batch is {self.max_batch}; expected 1..4096 trajectories")
        if not 0 <= self.grace_s <= 600:
            problems.append(f"grace_s is {self.grace_s}; expected 0..600 seconds")
        if not 0 <= self.metrics_port <= 65535:
            problems.append(f"metrics_port is {self.metrics_port}; expected 0 (off) or 1..65535")
        elif self.metrics_port and self.metrics_port == self.port:
            problems.append(f"metrics_port is {self.metrics_port}, the gRPC port; expected another port")
        if not 0 <= self.max_connection_age_s <= 86400:
            problems.append(f"max_connection_age_s is {self.max_connection_age_s}; expected 0 (never) .. 86400")
        if problems:
            raise ValueError("invalid server configuration: " + "; ".join(problems))
        self.artifacts, self.recordings = Path(self.artifacts), Path(self.recordings)
        return self
