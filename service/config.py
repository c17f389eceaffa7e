"""The server's configuration: one dataclass, every field documented and checked."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path


@dataclass
class ServerConfig:
    host: str = "127.0.0.1"
    # interface to listen on; loopback by default, nothing else can reach it
    port: int = 50051
    # TCP port; 0 picks a free one (the "serving on HOST:PORT" line names it)
    artifacts: Path = Path("artifacts")
    # the training pipeline's output: one directory per domain holding manifest.json and the ONNX graphs
    recordings: Path = Path("recordings")
    # where Rerun .rrd files are written (clients never choose a path); created when missing
    record_all: bool = False
    # record every Adjust, Describe and Extrapolate call, not only those that ask for it
    workers: int = max(2, os.cpu_count() or 1)
    # threads answering calls; the graphs are tiny and hold the GIL briefly, so about one per core suffices
    max_message_bytes: int = 4 * 1024 * 1024
    # largest request or response accepted; bigger ones fail with RESOURCE_EXHAUSTED
    grace_s: float = 5.0
    # on SIGTERM/SIGINT, seconds that calls in flight get to finish before they are cancelled
    log_calls: bool = True
    # one log line per call (method, domain, status code, latency)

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
