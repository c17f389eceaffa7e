"""The server's configuration: one dataclass, every field documented and checked.

Every field is a flag of ``python -m service`` (:mod:`service.__main__`) and, through
:func:`service.ops.envflags.apply_env`, also readable from the environment as ``NUDGE_<FLAG_IN_UPPER_SNAKE>``
(``--max-connection-age-s`` -> ``NUDGE_MAX_CONNECTION_AGE_S``): containers configure it either way.
"""

from __future__ import annotations

import ipaddress
import os
from dataclasses import dataclass, field
from pathlib import Path

LOOPBACK_NAMES = ("localhost",)
EVENT_LOOPS = ("uvloop", "asyncio")
"""The event loops a server can run on (``event_loop``)."""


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
    # allow clients to ask for a recording (record=True); off, such a call gets FAILED_PRECONDITION
    # (record_all still records every call)
    allow_recording: bool = True
    # recordings retention: oldest files are removed first so that the directory stays within each limit;
    # 0 turns a limit off. Bytes of all .rrd files together
    recordings_max_bytes: int = 1024**3
    # most .rrd files kept
    recordings_max_files: int = 1000
    # oldest .rrd kept, seconds since written (default one week)
    recordings_max_age_s: float = 7 * 24 * 3600.0
    # most Nudge calls admitted at once (computing or waiting for a compute thread); beyond it a call gets
    # RESOURCE_EXHAUSTED at once. Health and reflection are not counted (the event loop answers them
    # between calls)
    max_concurrent_rpcs: int = 32
    # longest feedback text accepted (characters); checked before any parsing
    max_feedback_chars: int = 256
    # threads computing heavy calls (recording, verifying more than one trajectory, batches over 64) in
    # each worker process; the others (one trajectory, verified or not) run on the event loop. Heavy calls
    # beyond it wait for a thread (up to their deadline)
    threads: int = max(2, os.cpu_count() or 1)
    # worker processes serving the one port (SO_REUSEPORT), each with its own models and simulator; more
    # than 1 starts a supervisor (service.ops.workers). Default: the cores available to this process
    workers: int = available_cores()
    # largest request or response accepted; bigger ones fail with RESOURCE_EXHAUSTED
    max_message_bytes: int = 4 * 1024 * 1024
    # most trajectories one batched Encode, Adjust, Describe or Extrapolate call may carry (Info reports it)
    max_batch: int = 64
    # most items of a batched call that asks for recordings (each item is one file): one call must not push
    # every other caller's recordings out of recordings_max_files (Info reports it)
    max_recorded_batch: int = 8
    # FetchRecording streams open at once (counted apart from max_concurrent_rpcs); beyond it
    # RESOURCE_EXHAUSTED (Info reports it)
    max_fetch_streams: int = 4
    # seconds one FetchRecording stream may take to be read to its end; a slower reader is cut off with
    # DEADLINE_EXCEEDED (Info reports it)
    fetch_stream_s: float = 60.0
    # on SIGTERM/SIGINT, seconds that calls in flight get to finish before they are cancelled
    grace_s: float = 5.0
    # one log line per call (method, domain, status code, latency), written off the serving threads;
    # health checks at DEBUG
    log_calls: bool = True
    # "text" (one readable line per event) or "json" (one JSON object per line)
    log_format: str = "text"
    # PEM certificate chain and private key: serve TLS instead of plaintext (both or neither)
    tls_cert: Path | None = None
    tls_key: Path | None = None
    # PEM CA bundle: require client certificates signed by it (mutual TLS; needs tls_cert)
    tls_client_ca: Path | None = None
    # file holding the bearer token every Nudge call must carry ("authorization: Bearer TOKEN"); health is
    # exempt. The token may come from the environment instead (NUDGE_TOKEN, read by python -m service)
    token_file: Path | None = None
    # the bearer token itself (from NUDGE_TOKEN or token_file); never logged, and left out of repr()
    token: str = field(default="", repr=False)
    # answer grpc server reflection (grpcurl's `list` and `describe`)
    reflection: bool = True
    # allow listening beyond loopback without TLS (plaintext and any token readable on the network)
    allow_insecure_remote: bool = False
    # Prometheus /metrics on this HTTP port of `host` (0 = off); with several workers the supervisor serves
    # all workers' metrics summed
    metrics_port: int = 0
    # seconds after which the server asks a client connection to go away (GOAWAY), so that long-lived
    # clients re-resolve and spread over new replicas; 0 = never
    max_connection_age_s: float = 300.0
    # keep each worker process on one CPU of those this process may use (service.ops.placement says when that
    # helps and when not); off by default
    pin_cpus: bool = False
    # the event loop every handler runs on (service.server.new_event_loop): "uvloop" (libuv's, the default:
    # less server CPU per call than asyncio's own, docs/scale.md) or "asyncio" (the standard library's)
    event_loop: str = "uvloop"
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
        if not 1 <= self.max_concurrent_rpcs <= 4096:
            problems.append(f"max_concurrent_rpcs is {self.max_concurrent_rpcs}; expected 1..4096")
        if not 1 <= self.max_feedback_chars <= 4096:
            problems.append(f"max_feedback_chars is {self.max_feedback_chars}; expected 1..4096")
        for name in ("recordings_max_bytes", "recordings_max_files", "recordings_max_age_s"):
            if getattr(self, name) < 0:
                problems.append(f"{name} is {getattr(self, name)}; expected >= 0 (0 = no limit)")
        if self.event_loop not in EVENT_LOOPS:
            problems.append(f"event_loop is {self.event_loop!r}; expected one of {EVENT_LOOPS}")
        if self.log_format not in ("text", "json"):
            problems.append(f"log_format is {self.log_format!r}; expected 'text' or 'json'")
        if (self.tls_cert is None) != (self.tls_key is None):
            problems.append(f"tls_cert is {self.tls_cert} and tls_key is {self.tls_key}; give both or neither")
        if self.tls_client_ca is not None and self.tls_cert is None:
            problems.append("tls_client_ca needs tls_cert and tls_key (mutual TLS is TLS first)")
        for name in ("tls_cert", "tls_key", "tls_client_ca", "token_file"):
            value = getattr(self, name)
            if value is not None and not Path(value).is_file():
                problems.append(f"{name} is {value}, which is not a readable file")
        if self.host and not self.loopback and self.tls_cert is None and not self.allow_insecure_remote:
            problems.append(f"host is {self.host}, beyond loopback, without TLS: calls and tokens would travel "
                            "in plaintext; give --tls-cert/--tls-key, or --allow-insecure-remote to accept that")
        if not 1 <= self.workers <= 64:
            problems.append(f"workers is {self.workers}; expected 1..64 processes")
        if not 1024 <= self.max_message_bytes <= 2**31 - 1:
            problems.append(f"max_message_bytes is {self.max_message_bytes}; expected 1024..{2**31 - 1}")
        if not 1 <= self.max_batch <= 4096:
            problems.append(f"max_batch is {self.max_batch}; expected 1..4096 trajectories")
        if not 1 <= self.max_recorded_batch <= 4096:
            problems.append(f"max_recorded_batch is {self.max_recorded_batch}; expected 1..4096 items")
        if not 1 <= self.max_fetch_streams <= 1024:
            problems.append(f"max_fetch_streams is {self.max_fetch_streams}; expected 1..1024")
        if not 0 < self.fetch_stream_s <= 86400:
            problems.append(f"fetch_stream_s is {self.fetch_stream_s}; expected 0 < seconds <= 86400")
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
        for name in ("tls_cert", "tls_key", "tls_client_ca", "token_file"):
            if getattr(self, name) is not None:
                setattr(self, name, Path(getattr(self, name)))
        return self

    @property
    def loopback(self) -> bool:
        """Whether ``host`` is reachable from this machine only."""
        if self.host in LOOPBACK_NAMES:
            return True
        try:
            return ipaddress.ip_address(self.host.strip("[]")).is_loopback
        except ValueError:
            return False
