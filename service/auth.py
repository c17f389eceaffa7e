"""Transport security: TLS (optionally mutual) server credentials, and bearer-token authentication.

A token server expects ``authorization: Bearer TOKEN`` on every call but ``grpc.health.v1`` (orchestrators
probe without secrets); a missing or wrong token gets UNAUTHENTICATED before the request is read any
further. Tokens are compared in constant time (:func:`hmac.compare_digest`).
"""

from __future__ import annotations

import hmac
from pathlib import Path

import grpc

from service.limits import EXEMPT_PREFIXES

HEALTH_PREFIX = EXEMPT_PREFIXES[0]


def server_credentials(cert: Path, key: Path, client_ca: Path | None = None) -> grpc.ServerCredentials:
    """TLS with ``cert``/``key``; with ``client_ca``, clients must present a certificate it signed."""
    pair = [(Path(key).read_bytes(), Path(cert).read_bytes())]
    if client_ca is None:
        return grpc.ssl_server_credentials(pair)
    return grpc.ssl_server_credentials(pair, root_certificates=Path(client_ca).read_bytes(),
                                       require_client_auth=True)


class TokenAuth(grpc.ServerInterceptor):
    """Refuses every call but health without the right bearer token. The check runs inside each call's
    handler (from its metadata), so the handler chosen per method is the same for every caller: the
    interceptors outside this one cache it."""

    def __init__(self, token: str):
        if not token:
            raise ValueError("TokenAuth needs a non-empty token")
        self._expected = f"Bearer {token}".encode()

    def intercept_service(self, continuation, details):
        handler = continuation(details)
        if handler is None or details.method.startswith(HEALTH_PREFIX):
            return handler
        if handler.unary_unary is not None:
            inner = handler.unary_unary

            def unary(request, context):
                self._check(context)
                return inner(request, context)

            return grpc.unary_unary_rpc_method_handler(unary, request_deserializer=handler.request_deserializer,
                                                       response_serializer=handler.response_serializer)
        if handler.unary_stream is not None:
            inner_stream = handler.unary_stream

            def stream(request, context):
                self._check(context)
                yield from inner_stream(request, context)

            return grpc.unary_stream_rpc_method_handler(stream, request_deserializer=handler.request_deserializer,
                                                        response_serializer=handler.response_serializer)
        if handler.stream_stream is not None:  # server reflection
            inner_bidi = handler.stream_stream

            def bidi(requests, context):
                self._check(context)
                yield from inner_bidi(requests, context)

            return grpc.stream_stream_rpc_method_handler(bidi, request_deserializer=handler.request_deserializer,
                                                         response_serializer=handler.response_serializer)
        return handler

    def _check(self, context: grpc.ServicerContext) -> None:
        ok = False
        for key, value in context.invocation_metadata() or ():
            if key == "authorization":
                given = value.encode() if isinstance(value, str) else bytes(value)
                ok |= hmac.compare_digest(given, self._expected)
        if not ok:
            context.abort(grpc.StatusCode.UNAUTHENTICATED,
                          "missing or wrong bearer token: send metadata 'authorization: Bearer TOKEN' "
                          "(python clients/cli.py --token-file FILE, or NUDGE_TOKEN)")
