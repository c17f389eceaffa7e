"""numpy arrays <-> ``nudge.v1.Tensor`` for the client: the shared codec (:mod:`nudge.wire`) with the
client's own error type and encoding names.

A Tensor carries its elements either as raw little-endian float32 ``data`` bytes (the default: one memcpy
each way, see ``tools/bench.py`` for the figures) or as a packed ``repeated float values`` list (readable
when a person types requests in grpcurl's JSON). The server answers in the encoding of the request.
"""

from __future__ import annotations

import numpy as np

from nudge import wire
from nudge.v1 import nudge_pb2 as pb

ENCODINGS = ("data", "values")
"""How a tensor's elements travel: raw bytes (``data``) or a packed float list (``values``)."""


class TensorError(ValueError):
    """An array cannot be sent, or a received Tensor does not hold what its shape says."""


def to_tensor(array, encoding: str = "data") -> pb.Tensor:
    """Any array-like of numbers -> a float32 Tensor with its shape, in ``encoding``."""
    if encoding not in ENCODINGS:
        raise TensorError(f"unknown tensor encoding {encoding!r}; expected one of {ENCODINGS}")
    try:
        return wire.to_tensor(array, values=encoding == "values")
    except wire.WireError as e:
        raise TensorError(str(e)) from None


def from_tensor(t: pb.Tensor, what: str = "tensor") -> np.ndarray:
    """A float32 Tensor -> a read-only float32 array of its stated shape."""
    try:
        arr = wire.to_array(t, what)
    except wire.WireError as e:
        raise TensorError(str(e)) from None
    # astype keeps native byte order for callers on big-endian hosts
    return arr.astype(np.float32, copy=False)
