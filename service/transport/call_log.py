"""One log line per call: method, domain, status code and handler latency, from a server interceptor.

The domain is the client's text: it is written quoted and cut (:func:`service.logs.quoted`), so that no
request can forge a log line or grow the log by more than a line. Health checks are logged at DEBUG:
an orchestrator probes every few seconds."""

from __future__ import annotations

import logging
import time

import grpc

from service.logs import quoted
from service.transport.interceptors import UnaryInterceptor

PROBES = "/grpc.health.v1."

log = logging.getLogger("service.calls")


class CallLog(UnaryInterceptor):
    """Wraps every unary-unary handler; streaming ones (health Watch, reflection) pass through unlogged."""

    def wrap(self, full_method: str, handler: grpc.RpcMethodHandler) -> grpc.RpcMethodHandler:
        inner = handler.unary_unary
        method = full_method.rsplit("/", 1)[-1]
        level = logging.DEBUG if full_method.startswith(PROBES) else logging.INFO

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
                domain = getattr(request, "domain", "")
                log.log(level, "%s domain=%s code=%s %.3f ms", method, quoted(domain) if domain else "-",
                        code.name, (time.perf_counter() - t0) * 1e3)

        return grpc.unary_unary_rpc_method_handler(logged, request_deserializer=handler.request_deserializer,
                                                   response_serializer=handler.response_serializer)
