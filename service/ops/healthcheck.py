"""``python -m service.ops.healthcheck [HOST:PORT]``: exit 0 when the server answers grpc.health.v1 SERVING.

The container's HEALTHCHECK (the image holds no grpc_health_probe binary). Default target:
127.0.0.1:$NUDGE_PORT (50051).
"""

from __future__ import annotations

import os
import sys

import grpc
from grpc_health.v1 import health_pb2, health_pb2_grpc


def serving(target: str, timeout: float = 2.0) -> bool:
    with grpc.insecure_channel(target) as channel:
        try:
            r = health_pb2_grpc.HealthStub(channel).Check(health_pb2.HealthCheckRequest(), timeout=timeout)
        except grpc.RpcError:
            return False
    return r.status == health_pb2.HealthCheckResponse.SERVING


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    target = argv[0] if argv else f"127.0.0.1:{os.environ.get('NUDGE_PORT', '50051')}"
    ok = serving(target)
    print("SERVING" if ok else f"not SERVING at {target}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
