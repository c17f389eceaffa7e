"""Server reflection under both names clients ask for: ``grpc.reflection.v1alpha`` (grpcio-reflection's) and
``grpc.reflection.v1`` (newer grpcurl, Postman, grpcui).

grpcio-reflection 1.85.1 ships only v1alpha. The v1 service's messages are the v1alpha ones under a new
package name (same fields, same numbers: grpc/reflection/v1/reflection.proto), so one servicer answers both,
the v1 method registered by name with the v1alpha message classes as its (identical) wire format.
"""

from __future__ import annotations

import grpc
from grpc_reflection.v1alpha import _async as reflection_async
from grpc_reflection.v1alpha import reflection
from grpc_reflection.v1alpha import reflection_pb2 as pb
from grpc_reflection.v1alpha import reflection_pb2_grpc

V1_SERVICE = "grpc.reflection.v1.ServerReflection"
V1ALPHA_SERVICE = reflection.SERVICE_NAME


def enable(registry, *service_names: str) -> None:
    """Reflection of ``service_names`` (and of both reflection services) in ``registry`` (a
    :class:`service.transport.pipeline.Registry`), answered by grpcio-reflection's asyncio servicer."""
    servicer = reflection_async.ReflectionServicer((*service_names, V1ALPHA_SERVICE, V1_SERVICE))
    reflection_pb2_grpc.add_ServerReflectionServicer_to_server(servicer, registry)
    registry.add_registered_method_handlers(V1_SERVICE, {
        "ServerReflectionInfo": grpc.stream_stream_rpc_method_handler(
            servicer.ServerReflectionInfo, request_deserializer=pb.ServerReflectionRequest.FromString,
            response_serializer=pb.ServerReflectionResponse.SerializeToString)})
