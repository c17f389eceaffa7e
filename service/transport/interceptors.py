"""The server's interceptors, each wrapping every registered unary-unary handler once: the base class and
:class:`UndecodableRequests`; the call log is in ``service.transport.call_log``.

Bytes that are no request message at all never reach a handler: :class:`UndecodableRequests` answers them
INVALID_ARGUMENT (grpc's own answer would be INTERNAL "Exception deserializing request!", with a traceback
in the log).
"""

from __future__ import annotations

import time
from collections.abc import Callable

import grpc
from google.protobuf.message import DecodeError

from nudge.errors import InvalidInput
from service.transport import status


class UnaryInterceptor(grpc.ServerInterceptor):
    """Calls :meth:`wrap` once per registered unary-unary method and caches the result; streaming handlers
    (health Watch, reflection) and unknown methods pass through."""

    def __init__(self):
        self._wrapped: dict[str, grpc.RpcMethodHandler] = {}

    def intercept_service(self, continuation, details):
        handler = self._wrapped.get(details.method)
        if handler is None:
            handler = continuation(details)
            if handler is None:  # an unknown method: not cached, or any client could grow the cache without end
                return None
            if handler.unary_unary is not None:
                handler = self.wrap(details.method, handler)
            self._wrapped[details.method] = handler  # the registered handler never changes per method
        return handler

    def wrap(self, method: str, handler: grpc.RpcMethodHandler) -> grpc.RpcMethodHandler:
        """``handler`` of ``method`` (e.g. "/nudge.v1.Nudge/Adjust") -> the handler to serve instead."""
        raise NotImplementedError


Finished = Callable[[object, grpc.StatusCode, float], None]
"""Told of one finished call: its request, its final status code and the handler's seconds."""


class TimedCalls(UnaryInterceptor):
    """Times every unary-unary handler and hands its request, final code and seconds to the callback that
    :meth:`finisher` made for the method once (the call log, the metrics)."""

    def finisher(self, method: str) -> Finished:
        raise NotImplementedError

    def wrap(self, method: str, handler: grpc.RpcMethodHandler) -> grpc.RpcMethodHandler:
        inner, finished = handler.unary_unary, self.finisher(method)

        def timed(request, context):
            t0 = time.perf_counter()
            failed = True
            try:
                response = inner(request, context)
                failed = False
                return response
            finally:
                # abort() sets the code before it raises; a handler that returns may have set one too
                code = context.code() or (grpc.StatusCode.UNKNOWN if failed else grpc.StatusCode.OK)
                finished(request, code, time.perf_counter() - t0)

        return grpc.unary_unary_rpc_method_handler(timed, request_deserializer=handler.request_deserializer,
                                                   response_serializer=handler.response_serializer)


class _Undecodable:
    """Stands in for a request whose bytes did not parse, so that the handler can answer for it."""

    def __init__(self, message_type: str, error: DecodeError):
        self.message_type, self.error = message_type, error


class UndecodableRequests(UnaryInterceptor):
    """Wraps every unary-unary handler: request bytes that do not parse get INVALID_ARGUMENT naming the
    message type expected."""

    def wrap(self, method: str, handler: grpc.RpcMethodHandler) -> grpc.RpcMethodHandler:
        if handler.request_deserializer is None:
            return handler
        parse, inner = handler.request_deserializer, handler.unary_unary
        # the generated stubs pass MessageClass.FromString
        cls = getattr(parse, "__self__", None)
        message_type = cls.DESCRIPTOR.full_name if hasattr(cls, "DESCRIPTOR") else "request"

        def deserialize(raw: bytes):
            try:
                return parse(raw)
            except DecodeError as e:
                return _Undecodable(message_type, e)

        def behaviour(request, context):
            if isinstance(request, _Undecodable):
                e = InvalidInput(f"the request bytes are not a valid {request.message_type} ({request.error}); "
                                 f"expected a serialized {request.message_type} message")
                context.abort(status.code_of(e), status.details(e))
            return inner(request, context)

        return grpc.unary_unary_rpc_method_handler(behaviour, request_deserializer=deserialize,
                                                   response_serializer=handler.response_serializer)
