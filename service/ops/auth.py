"""Transport security: TLS (optionally mutual) server credentials, and bearer-token authentication.

A token server expects ``authorization: Bearer TOKEN`` on every call but ``grpc.health.v1`` (orchestrators
probe without secrets); a missing or wrong token gets UNAUTHENTICATED before the request is read any
further. Tokens are compared in constant time (:func:`hmac.compare_digest`).
"""

from __future__ import annotations

import hmac
from pathlib import Path

import grpc


def server_credentials(cert: Path, key: Path, client_ca: Path | None = None) -> grpc.ServerCredentials:
    """TLS with ``cert``/``key``; with ``client_ca``, clients must present a certificate it signed."""
    pair = [(Path(key).read_bytes(), Path(cert).read_bytes())]
    if client_ca is None:
        return grpc.ssl_server_credentials(pair)
    return grpc.ssl_server_credentials(pair, root_certificates=Path(client_ca).read_bytes(),
                                       require_client_auth=True)


UNAUTHENTICATED = ("missing or wrong bearer token: send metadata 'authorization: Bearer TOKEN' "
                   "(python clients/cli.py --token-file FILE, or NUDGE_TOKEN)")


class TokenCheck:
    """Whether a call carries the right bearer token (``service.transport.pipeline`` asks it for every call
    but health, before the request is read any further)."""

    def __init__(self, token: str):
        if not token:
            raise ValueError("TokenCheck needs a non-empty token")
        self._expected = f"Bearer {token}".encode()

    def passes(self, metadata) -> bool:
        """``metadata``: the call's invocation metadata, (key, value) pairs."""
        ok = False
        for key, value in metadata or ():
            if key == "authorization":
                given = value.encode() if isinstance(value, str) else bytes(value)
                ok |= hmac.compare_digest(given, self._expected)
        return ok
