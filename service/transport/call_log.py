"""One log line per call: method, domain, status code and handler latency, from a server interceptor."""

from __future__ import annotations

import logging
import time

import grpc

from service.transport.interceptors import UnaryInterceptor

log = logging.getLogger("service.calls")


class CallLog(UnaryInterceptor):
    """Wraps every unary-unary handler; streaming ones (health Watch, reflection) pass through unlogged."""

    def wrap(self, method: str, handler: grpc.RpcMethodHandler) -> grpc.RpcMethodHandler:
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
