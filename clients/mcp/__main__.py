"""``python -m clients.mcp --target HOST:PORT [--http PORT]``: the nudge tools for MCP clients.

stdio by default (an MCP client starts this command and speaks on its stdin/stdout); ``--http PORT``
serves streamable HTTP at http://127.0.0.1:PORT/mcp instead. Connection options are the CLI's: --tls-ca,
--tls-cert/--tls-key, --token-file, each also read from NUDGE_TARGET, NUDGE_TLS_CA, NUDGE_TLS_CERT,
NUDGE_TLS_KEY, NUDGE_TOKEN_FILE (or the token itself in NUDGE_TOKEN).
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import fields

from clients.mcp.config import McpConfig
from clients.mcp.server import serve


def parser() -> argparse.ArgumentParser:
    c = McpConfig()
    ap = argparse.ArgumentParser(prog="python -m clients.mcp", description=__doc__.split("\n\n")[0],
                                 epilog=__doc__.split("\n\n", 1)[1])
    ap.add_argument("--target", default=c.target, help=f"the nudge service (default {c.target}; env NUDGE_TARGET)")
    ap.add_argument("--timeout", type=float, default=c.timeout, help=f"seconds per call (default {c.timeout:g})")
    ap.add_argument("--retries", type=int, default=c.retries, help=f"retries while unavailable (default {c.retries})")
    ap.add_argument("--tls-ca", default=c.tls_ca, help="PEM root certificates: TLS (env NUDGE_TLS_CA)")
    ap.add_argument("--tls-cert", default=c.tls_cert, help="PEM client certificate, mutual TLS (env NUDGE_TLS_CERT)")
    ap.add_argument("--tls-key", default=c.tls_key, help="PEM key of --tls-cert (env NUDGE_TLS_KEY)")
    ap.add_argument("--token-file", default=c.token_file,
                    help="file with the bearer token (env NUDGE_TOKEN_FILE, or the token in NUDGE_TOKEN)")
    ap.add_argument("--http", type=int, metavar="PORT", default=c.http,
                    help="serve streamable HTTP on this port instead of stdio")
    ap.add_argument("--host", default=c.host, help=f"the HTTP listener's address (default {c.host})")
    ap.add_argument("--inline-values", type=int, default=c.inline_values,
                    help=f"arrays up to this many numbers come inline, larger as resources (default {c.inline_values})")
    ap.add_argument("--stored-arrays", type=int, default=c.stored_arrays,
                    help=f"large arrays kept readable (default {c.stored_arrays})")
    ap.add_argument("--max-recording-bytes", type=int, default=c.max_recording_bytes,
                    help=f"largest recording a resource read fetches (default {c.max_recording_bytes})")
    return ap


def main(argv=None) -> int:
    ap = parser()
    args = ap.parse_args(argv)
    try:
        cfg = McpConfig(**{f.name: getattr(args, f.name) for f in fields(McpConfig)}).validate()
    except ValueError as e:
        ap.error(str(e))
    serve(cfg)
    return 0


if __name__ == "__main__":
    sys.exit(main())
