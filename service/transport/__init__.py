"""The gRPC side of the service: servicer, wire <-> engine converters, status map, interceptors."""
