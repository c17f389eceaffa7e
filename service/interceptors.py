"""The base of the server's interceptors: each wraps every registered unary-unary handler once."""

from __future__ import annotations

import grpc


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
                handler = self.wrap(details.method.rsplit("/", 1)[-1], handler)
            self._wrapped[details.method] = handler  # the registered handler never changes per method
        return handler

    def wrap(self, method: str, handler: grpc.RpcMethodHandler) -> grpc.RpcMethodHandler:
        """``handler`` of ``method`` (e.g. "Adjust") -> the handler to serve instead."""
        raise NotImplementedError
