"""A bare grpc-python echo server, the floor that benchmarks compare nudge against.

    python tools/bare_echo.py --port 50099 [--threads N]
    python tools/bare_echo.py --port 50099 --aio      # the same on grpc.aio, one event loop

Serves ``/nudge.v1.Nudge/Echo`` with no protobuf, interceptors or logging: the request bytes are the
response bytes (an EchoRequest and an EchoResponse share their encoding, so nudge's stubs can call it), and
grpc.health.v1, so that :class:`tools.server_process.ServerProcess`'s wait works unchanged. The two kinds
are the floors of the two server designs: grpc's thread-pool server and grpc.aio (nudge's), side by side in
``tools/bench_scale.py``.
"""

from __future__ import annotations

import argparse
import asyncio
import signal
import sys
import threading
from concurrent import futures
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import grpc
from grpc_health.v1 import _async as health_async
from grpc_health.v1 import health, health_pb2_grpc


def serve(host: str, port: int, threads: int) -> tuple[grpc.Server, int]:
    server = grpc.server(futures.ThreadPoolExecutor(max_workers=threads))
    echo = grpc.unary_unary_rpc_method_handler(lambda request, context: request)  # bytes in, bytes out
    server.add_generic_rpc_handlers((grpc.method_handlers_generic_handler("nudge.v1.Nudge", {"Echo": echo}),))
    health_pb2_grpc.add_HealthServicer_to_server(health.HealthServicer(), server)  # "" is SERVING
    bound = server.add_insecure_port(f"{host}:{port}")
    server.start()
    return server, bound


async def serve_aio(host: str, port: int, stop: threading.Event) -> None:
    """The same on grpc.aio until ``stop`` is set: an async handler on the server's event loop."""

    async def echo_request(request, context):
        return request

    server = grpc.aio.server()
    echo = grpc.unary_unary_rpc_method_handler(echo_request)
    server.add_generic_rpc_handlers((grpc.method_handlers_generic_handler("nudge.v1.Nudge", {"Echo": echo}),))
    health_pb2_grpc.add_HealthServicer_to_server(health_async.HealthServicer(), server)
    bound = server.add_insecure_port(f"{host}:{port}")
    await server.start()
    print(f"serving on {host}:{bound}", flush=True)
    while not stop.is_set():
        await asyncio.sleep(0.5)
    await server.stop(1)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="bare_echo.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("--host", default="127.0.0.1")
    ap.add_argument("--port", type=int, default=0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--aio", action="store_true", help="serve on grpc.aio instead of grpc's thread pool")
    ap.add_argument("--uvloop", action="store_true", help="with --aio: on uvloop's event loop")
    # ServerProcess passes these to every server it starts; the echo server has no use for them
    ap.add_argument("--artifacts")
    ap.add_argument("--recordings")
    a = ap.parse_args(argv)
    stop = threading.Event()
    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, lambda signum, frame: stop.set())
    if a.aio:
        if a.uvloop:
            import uvloop
            uvloop.run(serve_aio(a.host, a.port, stop))
        else:
            asyncio.run(serve_aio(a.host, a.port, stop))
        return 0
    server, port = serve(a.host, a.port, a.threads)
    print(f"serving on {a.host}:{port}", flush=True)
    while not stop.wait(0.5):
        pass
    server.stop(1).wait()
    return 0


if __name__ == "__main__":
    sys.exit(main())
