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
    """Refuses every call but health without the right bearer token."""

    def __init__(self, token: str):
        if not token:
            raise ValueError("TokenAuth needs a non-empty token")
        self._expected = f"Bearer {token}".encode()

        def refuse(request, context):
            context.abort(grpc.StatusCode.UNAUTHENTICATED,
                          "missing or wrong bearer token: send metadata 'authorization: Bearer TOKEN' "
                          "(python clients/cli.py --token-file FILE, or NUDGE_TOKEN)")

        self._refuse_unary = grpc.unary_unary_rpc_method_handler(refuse)
        self._refuse_stream = grpc.unary_stream_rpc_method_handler(refuse)

    def intercept_service(self, continuation, details):
        if details.method.startswith(HEALTH_PREFIX) or self._authorized(details.invocation_metadata):
            return continuation(details)
        handler = continuation(details)
        if handler is None:
            return None
        return self._refuse_unary if handler.unary_unary is not None else self._refuse_stream

    def _authorized(self, metadata) -> bool:
        ok = False
        for key, value in metadata or ():
            if key == "authorization":
                given = value.encode() if isinstance(value, str) else bytes(value)
                ok |= hmac.compare_digest(given, self._expected)
        return ok
