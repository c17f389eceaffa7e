"""Every unary call, counted and logged: one line per call (method, domain, status code, handler latency).

The count of calls in flight lets shutdown wait for exactly those: streaming calls (health Watch,
reflection) never end by themselves and would otherwise hold the server for its whole grace period.
"""

from __future__ import annotations

import logging
import threading
import time

import grpc

log = logging.getLogger("service.calls")


class CallLog(grpc.ServerInterceptor):
    """Wraps every unary-unary handler; streaming ones pass through, neither counted nor logged."""

    def __init__(self, log_calls: bool = True):
        self.log_calls = log_calls
        self.in_flight = 0
        self._idle = threading.Condition()
        self._wrapped: dict[str, grpc.RpcMethodHandler] = {}

    def wait_idle(self, timeout: float) -> bool:
        """Block until no unary call is in flight (True) or ``timeout`` seconds passed (False)."""
        with self._idle:
            return self._idle.wait_for(lambda: self.in_flight == 0, timeout)

    def intercept_service(self, continuation, details):
        handler = self._wrapped.get(details.method)
        if handler is None:
            handler = continuation(details)
            if handler is not None and handler.unary_unary is not None:
                handler = self._wrap(details.method.rsplit("/", 1)[-1], handler)
            self._wrapped[details.method] = handler  # the registered handler never changes per method
        if handler is not None and handler.unary_unary is not None:
            # counted on arrival (this runs before the call waits for a worker thread), so calls queued at
            # shutdown count as in flight; a call cancelled before its handler ran is never uncounted, which
            # only makes shutdown wait out the grace period
            with self._idle:
                self.in_flight += 1
        return handler

    def _wrap(self, method: str, handler: grpc.RpcMethodHandler) -> grpc.RpcMethodHandler:
        inner = handler.unary_unary
        idle = self._idle

        def logged(request, context):
            t0 = time.perf_counter()
            failed = True
            try:
                response = inner(request, context)
                failed = False
                return response
            finally:
                with idle:
                    self.in_flight -= 1
                    if not self.in_flight:
                        idle.notify_all()
                if self.log_calls:
                    # abort() sets the code before it raises; a handler that returns may have set one too
                    code = context.code() or (grpc.StatusCode.UNKNOWN if failed else grpc.StatusCode.OK)
                    log.info("%s domain=%s code=%s %.3f ms", method, getattr(request, "domain", "") or "-",
                             code.name, (time.perf_counter() - t0) * 1e3)

        return grpc.unary_unary_rpc_method_handler(logged, request_deserializer=handler.request_deserializer,
                                                   response_serializer=handler.response_serializer)
