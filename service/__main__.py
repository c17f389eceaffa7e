"""``python -m service``: serve the exported models over gRPC (see service/config.py for every option).

Every flag can also come from the environment as ``NUDGE_<FLAG>`` (``--max-batch`` -> ``NUDGE_MAX_BATCH``;
:mod:`service.envflags`); a flag on the command line wins. ``--workers N`` above 1 runs N worker processes
on the one port under a supervisor (:mod:`service.workers`).
"""

from __future__ import annotations

import argparse
import logging
import signal
import sys
import threading
from dataclasses import fields

from nudge.errors import NudgeError
from service.config import ServerConfig
from service.envflags import apply_env


def parser() -> argparse.ArgumentParser:
    d = ServerConfig()
    p = argparse.ArgumentParser(prog="python -m service", description="Serve nudge's exported models over gRPC.",
                                epilog="Every --flag is also read from the environment as NUDGE_FLAG "
                                       "(upper snake case, e.g. NUDGE_MAX_BATCH=32); the command line wins.")
    p.add_argument("--host", default=d.host, help=f"interface to listen on (default {d.host})")
    p.add_argument("--port", type=int, default=d.port, help=f"TCP port, 0 = any free one (default {d.port})")
    p.add_argument("--artifacts", default=str(d.artifacts), help="per-domain model directories (default %(default)s)")
    p.add_argument("--recordings", default=str(d.recordings), help="where .rrd files go (default %(default)s)")
    p.add_argument("--record-all", action="store_true", help="record every call, not only those that ask")
    p.add_argument("--threads", type=int, default=d.threads,
                   help="threads answering calls in each worker process (default %(default)s)")
    p.add_argument("--workers", type=int, default=d.workers,
                   help="worker processes on the one port, each with its own models (default %(default)s: "
                        "the cores available)")
    p.add_argument("--max-message-bytes", type=int, default=d.max_message_bytes,
                   help="largest request/response (default %(default)s)")
    p.add_argument("--max-batch", type=int, default=d.max_batch,
                   help="most trajectories in one batched call (default %(default)s)")
    p.add_argument("--grace", type=float, default=d.grace_s, dest="grace_s",
                   help="seconds calls in flight get at shutdown (default %(default)s)")
    p.add_argument("--no-call-log", action="store_false", dest="log_calls", help="no log line per call")
    p.add_argument("--metrics-port", type=int, default=d.metrics_port,
                   help="serve Prometheus /metrics on this port (default %(default)s = off)")
    p.add_argument("--max-connection-age-s", type=float, default=d.max_connection_age_s,
                   help="seconds before a client connection is asked to reconnect, so that clients rebalance "
                        "over replicas (default %(default)s; 0 = never)")
    p.add_argument("--reuse-port", action="store_true", help=argparse.SUPPRESS)  # set by the supervisor
    return p


def parse_args(argv=None) -> ServerConfig:
    p = parser()
    apply_env(p)
    a = p.parse_args(argv)
    config = ServerConfig(**{f.name: getattr(a, f.name) for f in fields(ServerConfig)})
    try:
        return config.validate()
    except ValueError as e:
        p.error(str(e))


def main(argv=None) -> int:
    config = parse_args(argv)
    from service import logs

    logs.start()
    try:
        if config.reuse_port:  # a supervisor's worker
            from service.workers import die_with_supervisor

            die_with_supervisor()
        if config.workers > 1:
            from service.workers import Supervisor

            return Supervisor(config, sys.argv[1:] if argv is None else list(argv)).run()
        return serve(config)
    finally:
        logs.stop()


def serve(config: ServerConfig) -> int:
    """One server process: start, print ``serving on HOST:PORT``, serve until SIGTERM/SIGINT."""
    log = logging.getLogger("service")
    # imported here so that --help and bad flags answer without loading grpc and onnxruntime
    from service.server import Server

    try:
        server = Server(config).start()
    except NudgeError as e:
        print(f"error: {e}", file=sys.stderr, flush=True)
        return 1
    except KeyboardInterrupt:  # Ctrl-C while the models load
        return 130
    stop = threading.Event()
    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, lambda signum, frame: stop.set())
    print(f"serving on {server.address}", flush=True)
    while not stop.wait(0.5):  # a timed wait keeps the main thread responsive to signals
        pass
    log.info("shutting down: health NOT_SERVING, up to %.1f s for calls in flight", config.grace_s)
    server.stop()
    log.info("stopped")
    return 0


if __name__ == "__main__":
    sys.exit(main())
