"""``python -m service``: serve the exported models over gRPC (see service/config.py for every option)."""

from __future__ import annotations

import argparse
import logging
import signal
import sys
import threading
from dataclasses import fields

from nudge.errors import NudgeError
from service.config import ServerConfig


def parse_args(argv=None) -> ServerConfig:
    d = ServerConfig()
    p = argparse.ArgumentParser(prog="python -m service", description="Serve nudge's exported models over gRPC.")
    p.add_argument("--host", default=d.host, help=f"interface to listen on (default {d.host})")
    p.add_argument("--port", type=int, default=d.port, help=f"TCP port, 0 = any free one (default {d.port})")
    p.add_argument("--artifacts", default=str(d.artifacts), help="per-domain model directories (default %(default)s)")
    p.add_argument("--recordings", default=str(d.recordings), help="where .rrd files go (default %(default)s)")
    p.add_argument("--record-all", action="store_true", help="record every call, not only those that ask")
    p.add_argument("--workers", type=int, default=d.workers, help=f"threads answering calls (default {d.workers})")
    p.add_argument("--max-message-bytes", type=int, default=d.max_message_bytes,
                   help=f"largest request/response (default {d.max_message_bytes})")
    p.add_argument("--grace", type=float, default=d.grace_s, dest="grace_s",
                   help=f"seconds calls in flight get at shutdown (default {d.grace_s})")
    p.add_argument("--no-call-log", action="store_false", dest="log_calls", help="no log line per call")
    a = p.parse_args(argv)
    config = ServerConfig(**{f.name: getattr(a, f.name) for f in fields(ServerConfig)})
    try:
        return config.validate()
    except ValueError as e:
        p.error(str(e))


def main(argv=None) -> int:
    config = parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(levelname)s %(name)s: %(message)s",
                        stream=sys.stderr)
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
