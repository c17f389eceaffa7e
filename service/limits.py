"""Admission control: a bounded number of Nudge calls at once, answered at once beyond it, with health's
own path.

grpc's thread pool queues every call it cannot start, without bound, and health checks queue behind them
(measured on main: 200 slow calls took 95 s to drain while 1 s health checks failed). Here the pool is
sized ``max_calls + MAX_WATCHES + SPARE_THREADS``, and :class:`Admission`

* answers a Nudge call beyond ``max_calls`` in flight with RESOURCE_EXHAUSTED at once (a few µs of a pool
  thread), so admitted calls are the only ones that hold threads;
* runs admitted calls on a compute pool of ``threads`` threads (the rest wait for a turn, up to their
  deadline): per-thread state (allocator arenas, onnxruntime and numpy scratch) then lives in ``threads``
  threads, not in every thread of the grpc pool (measured: with all of the pool's 56 threads taking calls,
  a 15 s soak grew RSS by 85 MB);
* never counts ``grpc.health.v1`` or reflection, so a free thread always answers them; at most
  ``MAX_WATCHES`` health Watch streams are open at once (each holds a thread for its life);
* at shutdown (:meth:`close`) refuses new calls with UNAVAILABLE, and :meth:`wait_idle` tells when the
  admitted ones are done.
"""

from __future__ import annotations

import threading
import time
from concurrent import futures

import grpc

EXEMPT_PREFIXES = ("/grpc.health.v1.Health/", "/grpc.reflection.")
"""Methods admission never refuses: probes and tooling must answer whatever the load."""
WATCH = "/grpc.health.v1.Health/Watch"
MAX_WATCHES = 16
"""Health Watch streams open at once; each holds a pool thread while it lasts."""
SPARE_THREADS = 8
"""Pool threads beyond admitted calls and watches: they answer health checks and refusals."""
NO_DEADLINE_S = 86400.0 * 365
"""A call whose time remaining exceeds this has no deadline (waits cannot take grpc's ~forever)."""
NOT_STARTED = "the server is shutting down and did not start this call; retry on another server"
"""UNAVAILABLE message of a call refused at shutdown: it never ran, so retrying it is always safe."""


def pool_size(max_calls: int, watches: int = MAX_WATCHES) -> int:
    """Threads the grpc pool needs so that admitted calls and watches never starve health."""
    return max_calls + watches + SPARE_THREADS


class Admission(grpc.ServerInterceptor):
    def __init__(self, max_calls: int, threads: int, max_watches: int = MAX_WATCHES):
        self.max_calls = max_calls
        self.max_watches = max_watches
        # where admitted calls run; beyond ``threads`` at once they queue (bounded: at most max_calls)
        self._compute = futures.ThreadPoolExecutor(max_workers=threads, thread_name_prefix="nudge-compute")
        self._cond = threading.Condition()
        # guarded by _cond
        self._in_flight = 0
        self._watches = 0
        self._closed = False
        # set at the end of the grace period: handlers stop at their next check (service.engine.Alive)
        self.stopping = threading.Event()
        self._wrapped: dict[str, grpc.RpcMethodHandler] = {}

    @property
    def in_flight(self) -> int:
        with self._cond:
            return self._in_flight

    def shutdown(self) -> None:
        """Let the compute threads end (calls still running finish first; none is waited for)."""
        self._compute.shutdown(wait=False, cancel_futures=True)

    def close(self) -> None:
        """Refuse every new Nudge call with UNAVAILABLE (calls already admitted go on)."""
        with self._cond:
            self._closed = True

    def wait_idle(self, timeout: float) -> int:
        """Wait up to ``timeout`` s for the admitted calls to finish; -> how many are still running."""
        end = time.monotonic() + timeout
        with self._cond:
            while self._in_flight and (left := end - time.monotonic()) > 0:
                self._cond.wait(left)
            return self._in_flight

    def intercept_service(self, continuation, details):
        method = details.method
        handler = self._wrapped.get(method)
        if handler is None:
            handler = continuation(details)
            if handler is None:  # unknown method: not cached (any client could grow the cache)
                return None
            if method == WATCH and handler.unary_stream is not None:
                handler = self._wrap_watch(handler)
            elif not method.startswith(EXEMPT_PREFIXES) and handler.unary_unary is not None:
                handler = self._wrap_call(handler)
            elif not method.startswith(EXEMPT_PREFIXES) and handler.unary_stream is not None:
                handler = self._wrap_stream(handler)
            self._wrapped[method] = handler
        return handler

    def _wrap_call(self, handler: grpc.RpcMethodHandler) -> grpc.RpcMethodHandler:
        inner = handler.unary_unary

        def admitted(request, context):
            self._admit(context)
            try:
                remaining = context.time_remaining()
                if remaining is not None and remaining > NO_DEADLINE_S:
                    remaining = None  # a call without a deadline: grpc reports ~forever, beyond a wait's range
                work = self._compute.submit(inner, request, context)
                try:
                    return work.result(timeout=remaining)
                except futures.TimeoutError:
                    if work.cancel():  # never started: nothing runs on
                        context.abort(grpc.StatusCode.DEADLINE_EXCEEDED,
                                      f"no free thread within the call's deadline ({remaining:.3f} s)")
                    return work.result()  # started: it sees its deadline at its next check and ends
            finally:
                self._release()

        return grpc.unary_unary_rpc_method_handler(admitted, request_deserializer=handler.request_deserializer,
                                                   response_serializer=handler.response_serializer)

    def _admit(self, context) -> None:
        """Count one more Nudge call in flight, or abort it: shutting down, or at the limit."""
        with self._cond:
            if self._closed:
                context.abort(grpc.StatusCode.UNAVAILABLE, NOT_STARTED)
            if self._in_flight >= self.max_calls:
                context.abort(grpc.StatusCode.RESOURCE_EXHAUSTED,
                              f"the server is at its limit of {self.max_calls} calls in flight "
                              "(--max-concurrent-rpcs); retry with backoff")
            self._in_flight += 1

    def _release(self) -> None:
        with self._cond:
            self._in_flight -= 1
            self._cond.notify_all()

    def _wrap_stream(self, handler: grpc.RpcMethodHandler) -> grpc.RpcMethodHandler:
        """A server-streaming Nudge call (FetchRecording) counts as a call in flight while it streams: it
        holds a gRPC thread for as long as its client takes to read, so uncounted, slow readers could take
        every thread from health."""
        inner = handler.unary_stream

        def admitted(request, context):
            self._admit(context)
            try:
                yield from inner(request, context)
            finally:
                self._release()

        return grpc.unary_stream_rpc_method_handler(admitted, request_deserializer=handler.request_deserializer,
                                                    response_serializer=handler.response_serializer)

    def _wrap_watch(self, handler: grpc.RpcMethodHandler) -> grpc.RpcMethodHandler:
        inner = handler.unary_stream

        def watch(request, context):
            with self._cond:
                if self._watches >= self.max_watches:
                    context.abort(grpc.StatusCode.RESOURCE_EXHAUSTED,
                                  f"the server already streams {self.max_watches} health Watch calls; use Check "
                                  "or retry later")
                self._watches += 1
            try:
                yield from inner(request, context)
            finally:
                with self._cond:
                    self._watches -= 1

        return grpc.unary_stream_rpc_method_handler(watch, request_deserializer=handler.request_deserializer,
                                                    response_serializer=handler.response_serializer)
