"""One log line per call: method, domain, status code and handler latency, from a server interceptor."""

from __future__ import annotations

import logging
import time

import grpc

log = logging.getLogger("service.calls")


class CallLog(grpc.ServerInterceptor):
    """Wraps every unary-unary handler; streaming ones (health Watch, reflection) pass through unlogged."""

    def __init__(self):
        self._wrapped: dict[str, grpc.RpcMethodHandler] = {}

    def intercept_service(self, continuation, details):
        handler = self._wrapped.get(details.method)
        if handler is None:
            handler = continuation(details)
            if handler is None:  # an unknown method: not cached, or any client could grow the cache without end
                return None
            if handler.unary_unary is not None:
                handler = self._wrap(details.method.rsplit("/", 1)[-1], handler)
            self._wrapped[details.method] = handler  # the registered handler never changes per method
        return handler

    @staticmethod
    def _wrap(method: str, handler: grpc.RpcMethodHandler) -> grpc.RpcMethodHandler:
        inner = handler.unary_unary

        def logged(request, context):
            t0 = time.perf_counter()
            failed = True
            try:
                response = inner(request, context)
                failed = False
                return response
            finally:
                # abort() sets the code before it raises; a handler that returns may have set one too
                code = context.code() or (grpc.StatusCode.UNKNOWN if failed else grpc.StatusCode.OK)
                log.info("%s domain=%s code=%s %.3f ms", method, getattr(request, "domain", "") or "-",
                         code.name, (time.perf_counter() - t0) * 1e3)

        return grpc.unary_unary_rpc_method_handler(logged, request_deserializer=handler.request_deserializer,
                                                   response_serializer=handler.response_serializer)
