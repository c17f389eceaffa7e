"""``python -m service``: serve the exported models over gRPC (see service/config.py for every option).

Every flag can also come from the environment as ``NUDGE_<FLAG>`` (``--max-batch`` -> ``NUDGE_MAX_BATCH``;
:mod:`service.ops.envflags`); a flag on the command line wins. ``--workers N`` above 1 runs N worker processes
on the one port under a supervisor (:mod:`service.ops.workers`).
"""

from __future__ import annotations

import argparse
import logging
import os
import signal
import sys
import threading
from dataclasses import fields
from pathlib import Path

from nudge.errors import NudgeError
from service.config import EVENT_LOOPS, ServerConfig
from service.ops.envflags import apply_env, unknown
from service.ops.memory import fix_malloc_thresholds, freeze_startup_objects

TOKEN_ENV = "NUDGE_TOKEN"
"""Environment variable holding the bearer token (instead of --token-file)."""


def parser() -> argparse.ArgumentParser:
    d = ServerConfig()
    p = argparse.ArgumentParser(prog="python -m service", description="Serve nudge's exported models over gRPC.",
                                epilog="Every --flag is also read from the environment as NUDGE_FLAG "
                                       "(upper snake case, e.g. NUDGE_MAX_BATCH=32); the command line wins.")
    p.add_argument("--host", default=d.host, help=f"interface to listen on (default {d.host}); beyond loopback "
                   "needs --tls-cert/--tls-key or --allow-insecure-remote")
    p.add_argument("--port", type=int, default=d.port, help=f"TCP port, 0 = any free one (default {d.port})")
    p.add_argument("--artifacts", default=str(d.artifacts), help="per-domain model directories (default %(default)s)")
    p.add_argument("--recordings", default=str(d.recordings), help="where .rrd files go (default %(default)s)")
    p.add_argument("--record-all", action="store_true", help="record every call, not only those that ask")
    p.add_argument("--allow-recording", action=argparse.BooleanOptionalAction, default=d.allow_recording,
                   help="honour a call's record=True (default on; off: FAILED_PRECONDITION)")
    p.add_argument("--recordings-max-bytes", type=int, default=d.recordings_max_bytes,
                   help=f"keep at most this many bytes of .rrd files, oldest removed first; 0 = no limit "
                   f"(default {d.recordings_max_bytes})")
    p.add_argument("--recordings-max-files", type=int, default=d.recordings_max_files,
                   help=f"keep at most this many .rrd files; 0 = no limit (default {d.recordings_max_files})")
    p.add_argument("--recordings-max-age-s", type=float, default=d.recordings_max_age_s,
                   help=f"remove .rrd files older than this; 0 = no limit (default {d.recordings_max_age_s:.0f})")
    p.add_argument("--max-concurrent-rpcs", type=int, default=d.max_concurrent_rpcs,
                   help=f"Nudge calls admitted at once; more get RESOURCE_EXHAUSTED (default {d.max_concurrent_rpcs})")
    p.add_argument("--max-feedback-chars", type=int, default=d.max_feedback_chars,
                   help=f"longest feedback text accepted (default {d.max_feedback_chars})")
    p.add_argument("--threads", type=int, default=d.threads,
                   help="threads computing heavy calls (recording, verifying several trajectories, batches over "
                        "64) in each worker process; the others run on its event loop (default %(default)s)")
    p.add_argument("--workers", type=int, default=d.workers,
                   help="worker processes on the one port, each with its own models (default %(default)s: "
                        "the cores available)")
    p.add_argument("--pin-cpus", action="store_true", default=d.pin_cpus, dest="pin_cpus",
                   help="keep each worker process on one of the CPUs available (faster on dedicated cores; "
                        "off by default)")
    p.add_argument("--event-loop", choices=EVENT_LOOPS, default=d.event_loop,
                   help="the event loop the handlers run on: uvloop (less CPU per call) or asyncio's own "
                        "(default %(default)s)")
    p.add_argument("--max-message-bytes", type=int, default=d.max_message_bytes,
                   help="largest request/response (default %(default)s)")
    p.add_argument("--max-batch", type=int, default=d.max_batch,
                   help="most trajectories in one batched call (default %(default)s)")
    p.add_argument("--max-recorded-batch", type=int, default=d.max_recorded_batch,
                   help="most items of a batched call that asks for recordings, one file each (default %(default)s)")
    p.add_argument("--max-fetch-streams", type=int, default=d.max_fetch_streams,
                   help="FetchRecording streams at once, apart from --max-concurrent-rpcs (default %(default)s)")
    p.add_argument("--fetch-stream-s", type=float, default=d.fetch_stream_s,
                   help="seconds a FetchRecording stream may take to be read; slower readers are cut off "
                        "(default %(default)s)")
    p.add_argument("--grace", type=float, default=d.grace_s, dest="grace_s",
                   help=f"seconds calls in flight get at shutdown; calls still running then get UNAVAILABLE "
                   f"(default {d.grace_s})")
    p.add_argument("--no-call-log", action="store_false", dest="log_calls", help="no log line per call")
    p.add_argument("--log-format", choices=("text", "json"), default=d.log_format, help="log lines as text or JSON")
    p.add_argument("--tls-cert", type=Path, default=None, help="PEM certificate chain: serve TLS (with --tls-key)")
    p.add_argument("--tls-key", type=Path, default=None, help="PEM private key of --tls-cert")
    p.add_argument("--tls-client-ca", type=Path, default=None,
                   help="PEM CA bundle: require client certificates it signed (mutual TLS)")
    p.add_argument("--token-file", type=Path, default=None,
                   help=f"file with the bearer token Nudge calls must send (or set {TOKEN_ENV}); health is exempt")
    p.add_argument("--reflection", action=argparse.BooleanOptionalAction, default=d.reflection,
                   help="answer grpc server reflection (default on)")
    p.add_argument("--allow-insecure-remote", action="store_true",
                   help="allow a non-loopback --host without TLS (plaintext on the network)")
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
    from service.ops.placement import WORKER_INDEX_ENV
    from service.ops.workers import SUPERVISOR_ENV

    # NUDGE_TARGET is the CLI's; a shell that sets it for the CLI also starts servers
    for name in unknown(p, others=(TOKEN_ENV, SUPERVISOR_ENV, WORKER_INDEX_ENV, "NUDGE_TARGET")):
        print(f"warning: {name} is set but names no flag of python -m service; ignored", file=sys.stderr)
    a = p.parse_args(argv)
    values = {f.name: getattr(a, f.name) for f in fields(ServerConfig) if hasattr(a, f.name)}
    config = ServerConfig(**values)
    try:
        config.validate()
        config.token = read_token(config.token_file, os.environ.get(TOKEN_ENV, ""))
    except ValueError as e:
        p.error(str(e))
    return config


def pin_cpu(config: ServerConfig) -> int | None:
    """With --pin-cpus, a serving process (not a supervisor) stays on its CPU (service.ops.placement)."""
    if not config.pin_cpus or config.workers > 1:
        return None
    from service.ops.placement import pin_this_process

    return pin_this_process()


def read_token(path: Path | None, env: str) -> str:
    """The bearer token from ``path`` (stripped) or else the environment's value; "" = no authentication."""
    if path is None:
        return env.strip()
    token = Path(path).read_text().strip()
    if not token:
        raise ValueError(f"token_file {path} is empty; expected the bearer token on its first line")
    return token


def main(argv=None) -> int:
    config = parse_args(argv)
    from service.ops import logs

    # before the first thread starts (the log writer's): every thread inherits the pin
    cpu = pin_cpu(config)
    logs.start(config.log_format)
    if cpu is not None:
        logging.getLogger("service").info("pinned to CPU %d (--pin-cpus)", cpu)
    try:
        if config.reuse_port:  # a supervisor's worker
            from service.ops.workers import die_with_supervisor

            die_with_supervisor()
        if config.workers > 1:
            from service.ops.workers import Supervisor

            return Supervisor(config, sys.argv[1:] if argv is None else list(argv)).run()
        return serve(config)
    finally:
        logs.stop()


def serve(config: ServerConfig) -> int:
    """One server process: start, print ``serving on HOST:PORT``, serve until SIGTERM/SIGINT."""
    log = logging.getLogger("service")
    fix_malloc_thresholds()
    # imported here so that --help and bad flags answer without loading grpc and onnxruntime
    from service.server import Server

    try:
        server = Server(config).start()
    except NudgeError as e:
        print(f"error: {e}", file=sys.stderr, flush=True)
        return 1
    except KeyboardInterrupt:  # Ctrl-C while the models load
        return 130
    freeze_startup_objects()  # what the start loaded stays out of every garbage collection pass
    stop = threading.Event()
    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, lambda signum, frame: stop.set())
    print(f"serving on {server.address}", flush=True)
    while not stop.wait(0.5):  # a timed wait keeps the main thread responsive to signals
        pass
    log.info("shutting down: health NOT_SERVING, up to %.1f s for calls in flight", config.grace_s)
    left = server.stop()
    log.info("stopped" if not left else f"stopped with {left} handler(s) still running; exiting without them")
    # out at once: Python cannot stop a thread, and a handler inside one long simulation step would hold the
    # exit (the pool's threads are joined at interpreter exit; its call was already answered UNAVAILABLE and
    # its recording, if any, is a temporary file that the next start removes); the interpreter's own
    # teardown (onnxruntime, MuJoCo, rerun) took 0.3-1.2 s more, past the documented grace + 1 s
    from service.ops import logs

    logs.stop()  # the queue's lines, written before the exit skips every finaliser
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)


if __name__ == "__main__":
    sys.exit(main())
