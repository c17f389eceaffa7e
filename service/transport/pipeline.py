"""What every call passes on its way to its servicer and back: one async handler per method, built once at
start. The server (grpc.aio) runs every handler on its one event loop; no interceptor chain runs per call.

A Nudge unary call, in order:

1. the bearer token (when the server has one): UNAUTHENTICATED without it;
2. admission (:class:`service.ops.admission.Admission`): UNAVAILABLE while shutting down, RESOURCE_EXHAUSTED at
   the limit;
3. request bytes that did not parse (:mod:`service.transport.undecodable`): INVALID_ARGUMENT;
4. the servicer's method, on the loop when light, on the compute pool when heavy
   (:func:`service.transport.servicer.is_heavy`);
5. an exception becomes a status code and message (:func:`service.transport.status.answer`);
6. the finishers (call log, metrics) are told the request, the final code and the seconds taken.

FetchRecording (server streaming) passes 1, 3 and 5; it is counted apart from the calls in flight (at most
``--max-fetch-streams`` at once) and cut off when it is not read to its end within ``--fetch-stream-s``, so
that a slow reader holds a stream's place for a bounded time and never a computing call's. Every unary
answer is checked against the send limit before it leaves (:mod:`service.transport.reply_size`). Health Check passes 6 only; health Watch streams are bounded in number;
reflection passes the token check; undecodable health requests (Check and Watch) and reflection requests get
INVALID_ARGUMENT too. Methods the servicers do not name are grpc's: UNIMPLEMENTED.
"""

from __future__ import annotations

import asyncio
import functools
import threading
import time
from collections.abc import Callable

import grpc

from service.ops import deadlines
from service.ops.admission import EXEMPT_PREFIXES, NO_DEADLINE_S, WATCH, Admission, Refusal, StreamExpired
from service.ops.auth import UNAUTHENTICATED, TokenCheck
from service.transport import reply_size, status
from service.transport.undecodable import Undecodable, tolerant

Finished = Callable[[object, grpc.StatusCode, float], None]
"""Told of one finished unary call: its request, its final status code and the handler's seconds."""
Finisher = Callable[[str], Finished]
"""Makes the :data:`Finished` of one method (e.g. "/nudge.v1.Nudge/Adjust"), once at start."""
Heavy = Callable[[str, object], bool]
"""(method name, request) -> whether the call runs on the compute pool."""

OK, CANCELLED = grpc.StatusCode.OK, grpc.StatusCode.CANCELLED


class Registry:
    """Stands in for the server while the generated ``add_*Servicer_to_server`` functions register their
    methods, so that every handler is wrapped before the real server sees it."""

    def __init__(self):
        # "nudge.v1.Nudge" -> {"Adjust": handler, ...}
        self.services: dict[str, dict[str, grpc.RpcMethodHandler]] = {}

    def add_generic_rpc_handlers(self, handlers) -> None:
        pass  # the generated code registers each service twice; the registered form below is the one kept

    def add_registered_method_handlers(self, service: str, handlers: dict[str, grpc.RpcMethodHandler]) -> None:
        self.services[service] = dict(handlers)


class Pipeline:
    def __init__(self, admission: Admission, heavy: Heavy, stopping: threading.Event,
                 token: TokenCheck | None = None, finishers: tuple[Finisher, ...] = (),
                 max_answer_bytes: int = 4 * 1024 * 1024, stream_limit_s: float = 60.0):
        self.admission = admission
        self.heavy = heavy
        self.stopping = stopping
        self.token = token
        self.finishers = finishers
        # the send limit gRPC applies after the handler: checked before, so the log says what the client got
        self.max_answer_bytes = max_answer_bytes
        # seconds one server-streaming call may take to be read to its end
        self.stream_limit_s = stream_limit_s

    def install(self, registry: Registry, server: grpc.aio.Server) -> None:
        """Every method of ``registry``, wrapped, on ``server``."""
        for service, handlers in registry.services.items():
            wrapped = {name: self.wrap(f"/{service}/{name}", h) for name, h in handlers.items()}
            server.add_generic_rpc_handlers((grpc.method_handlers_generic_handler(service, wrapped),))
            server.add_registered_method_handlers(service, wrapped)

    def wrap(self, method: str, handler: grpc.RpcMethodHandler) -> grpc.RpcMethodHandler:
        if method == WATCH:
            return grpc.unary_stream_rpc_method_handler(self._watch(method, handler.unary_stream),
                                                        tolerant(handler.request_deserializer),
                                                        handler.response_serializer)
        if method.startswith(EXEMPT_PREFIXES):
            if handler.unary_unary is not None:  # health Check
                return grpc.unary_unary_rpc_method_handler(self._timed(method, handler.unary_unary),
                                                           tolerant(handler.request_deserializer),
                                                           handler.response_serializer)
            if handler.stream_stream is not None:  # reflection
                return grpc.stream_stream_rpc_method_handler(self._reflection(method, handler.stream_stream),
                                                             tolerant(handler.request_deserializer),
                                                             handler.response_serializer)
            return handler
        if handler.unary_unary is not None:
            return grpc.unary_unary_rpc_method_handler(self._unary(method, handler.unary_unary),
                                                       tolerant(handler.request_deserializer),
                                                       handler.response_serializer)
        if handler.unary_stream is not None:
            return grpc.unary_stream_rpc_method_handler(self._stream(method, handler.unary_stream),
                                                        tolerant(handler.request_deserializer),
                                                        handler.response_serializer)
        raise ValueError(f"{method}: only unary and server-streaming Nudge methods are served")

    # --- Nudge calls --------------------------------------------------------------------------------

    def _refusal(self, context) -> Refusal | None:
        """Steps 1 and 2: None when the call may run (it is then counted in flight)."""
        if self.token is not None and not self.token.passes(context.invocation_metadata()):
            return grpc.StatusCode.UNAUTHENTICATED, UNAUTHENTICATED
        return self.admission.enter()

    def _unary(self, method: str, inner) -> Callable:
        name = method.rsplit("/", 1)[-1]
        finished = tuple(f(method) for f in self.finishers)
        admission, heavy, stopping, refusal_of = self.admission, self.heavy, self.stopping, self._refusal
        max_answer = self.max_answer_bytes
        clock = time.perf_counter

        async def call(request, context):
            t0 = clock()
            code = CANCELLED  # until known: a handler cancelled while it waits on the pool ends so
            response = None
            try:
                refusal = refusal_of(context)
                if refusal is None:
                    offloaded = False
                    try:
                        if type(request) is Undecodable:
                            raise request.problem()
                        if heavy(name, request):
                            offloaded = True  # from here the pool thread leaves admission
                            remaining = context.time_remaining()
                            bounded = None if remaining is None or remaining > NO_DEADLINE_S else remaining
                            work = deadlines.bound(functools.partial(inner, request, context), bounded)
                            response = await admission.offload(work, remaining)
                        else:
                            response = inner(request, context)
                        reply_size.check_answer(response, max_answer, name)
                    except Exception as e:  # noqa: BLE001 - every error leaves as a status code
                        refusal = status.answer(e, name, stopping.is_set(), context.time_remaining())
                    finally:
                        if not offloaded:
                            admission.leave()
                code = OK if refusal is None else refusal[0]
            finally:
                seconds = clock() - t0
                if code is CANCELLED:  # grpc cancelled the handler: at the call's deadline, the client's code
                    remaining = context.time_remaining()
                    if remaining is not None and remaining < status.DEADLINE_SLACK_S:
                        code = grpc.StatusCode.DEADLINE_EXCEEDED
                for f in finished:
                    f(request, code, seconds)
            if refusal is not None:
                await context.abort(*refusal)
            return response

        return call

    def _stream(self, method: str, inner) -> Callable:
        """A coroutine writing each piece with ``context.write``, each write bounded by what is left of the
        stream's time limit: a reader that stalls is cut off then (DEADLINE_EXCEEDED), not at its own
        deadline or at --max-connection-age-s."""
        name = method.rsplit("/", 1)[-1]
        admission, stopping, limit_s = self.admission, self.stopping, self.stream_limit_s
        token = self.token

        async def stream(request, context):
            if token is not None and not token.passes(context.invocation_metadata()):
                await context.abort(grpc.StatusCode.UNAUTHENTICATED, UNAUTHENTICATED)
            refusal = admission.open_stream()
            if refusal is not None:
                await context.abort(*refusal)
            end = time.monotonic() + limit_s
            try:
                try:
                    if type(request) is Undecodable:
                        raise request.problem()
                    for piece in inner(request, context):  # checks the request before the first piece
                        left = end - time.monotonic()
                        try:
                            if left <= 0:
                                raise asyncio.TimeoutError
                            await asyncio.wait_for(context.write(piece), left)
                        except asyncio.TimeoutError:
                            raise StreamExpired(f"the stream was not read to its end within {limit_s:g} s, this "
                                                "server's limit for one stream (--fetch-stream-s); read it "
                                                "faster, or fetch it again") from None
                except Exception as e:  # noqa: BLE001
                    refusal = status.answer(e, name, stopping.is_set(), context.time_remaining())
            finally:
                admission.close_stream()
            if refusal is not None:
                await context.abort(*refusal)

        return stream

    # --- health and reflection ----------------------------------------------------------------------

    def _timed(self, method: str, inner) -> Callable:
        finished = tuple(f(method) for f in self.finishers)
        clock = time.perf_counter

        async def call(request, context):
            t0, code = clock(), grpc.StatusCode.UNKNOWN
            try:
                if type(request) is Undecodable:
                    await context.abort(*status.answer(request.problem(), method, False, None))
                response = await inner(request, context)
                code = OK
                return response
            except BaseException:
                code = context.code() or grpc.StatusCode.UNKNOWN  # abort() set it before it raised
                raise
            finally:
                seconds = clock() - t0
                for f in finished:
                    f(request, code, seconds)

        return call

    def _watch(self, method: str, inner) -> Callable:
        """Health Watch writes its updates with ``context.write`` (a coroutine, not a generator)."""
        admission = self.admission

        async def watch(request, context):
            if type(request) is Undecodable:
                await context.abort(*status.answer(request.problem(), method, False, None))
            refusal = admission.open_watch()
            if refusal is not None:
                await context.abort(*refusal)
            try:
                await inner(request, context)
            finally:
                admission.close_watch()

        return watch

    def _reflection(self, method: str, inner) -> Callable:
        """Reflection's stream: the token checked first (when the server has one); a request whose bytes do not
        parse ends it INVALID_ARGUMENT before the servicer sees it."""
        token = self.token

        async def decoded(requests, context):
            async for request in requests:
                if type(request) is Undecodable:
                    await context.abort(*status.answer(request.problem(), method, False, None))
                yield request

        async def bidi(requests, context):
            if token is not None and not token.passes(context.invocation_metadata()):
                await context.abort(grpc.StatusCode.UNAUTHENTICATED, UNAUTHENTICATED)
            async for response in inner(decoded(requests, context), context):
                yield response

        return bidi

