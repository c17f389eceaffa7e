"""The server's configuration: one dataclass, every field documented and checked."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path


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
    # threads answering calls; the graphs are tiny and hold the GIL briefly, so about one per core suffices
    workers: int = max(2, os.cpu_count() or 1)
    # largest request or response accepted; bigger ones fail with RESOURCE_EXHAUSTED
    max_message_bytes: int = 4 * 1024 * 1024
    # on SIGTERM/SIGINT, seconds that calls in flight get to finish before they are cancelled
    grace_s: float = 5.0
    # one log line per call (method, domain, status code, latency)
    log_calls: bool = True

    def validate(self) -> "ServerConfig":
        problems = []
        if not self.host:
            problems.append("host is empty; expected an address such as 127.0.0.1")
        if not 0 <= self.port <= 65535:
            problems.append(f"port is {self.port}; expected 0..65535 (0 = any free port)")
        if not 1 <= self.workers <= 256:
            problems.append(f"workers is {self.workers}; expected 1..256")
        if not 1024 <= self.max_message_bytes <= 2**31 - 1:
            problems.append(f"max_message_bytes is {self.max_message_bytes}; expected 1024..{2**31 - 1}")
        if not 0 <= self.grace_s <= 600:
            problems.append(f"grace_s is {self.grace_s}; expected 0..600 seconds")
        if problems:
            raise ValueError("invalid server configuration: " + "; ".join(problems))
        self.artifacts, self.recordings = Path(self.artifacts), Path(self.recordings)
        return self
