"""The gRPC side of the service: servicer, wire <-> engine converters, status map, the per-call pipeline."""
