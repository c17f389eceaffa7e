"""Clients of the nudge.v1 service.

- :class:`clients.client.NudgeClient`: the typed Python client (numpy in, frozen dataclasses out; see
  :mod:`clients.results`), with deadlines and bounded retry on UNAVAILABLE.
- ``python clients/cli.py``: the command line (info, health, encode, adjust, describe, extrapolate).
- :mod:`clients.arrays`: numpy <-> Tensor through the shared codec :mod:`nudge.wire`.

The service benchmark, which drives this client, is ``python tools/bench.py`` (not part of the package).

Importing this package loads nothing heavy; ``from clients import NudgeClient`` loads grpc and numpy.
"""


def __getattr__(name):
    # lazy, so that `import clients.bootstrap` works under a python that has neither grpc nor numpy
    if name in ("NudgeClient", "NudgeClientError"):
        from clients import client
        return getattr(client, name)
    raise AttributeError(f"module 'clients' has no attribute {name!r}")


__all__ = ["NudgeClient", "NudgeClientError"]
