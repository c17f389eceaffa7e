"""numpy arrays <-> ``nudge.v1.Tensor``: the one place the client converts tensors.

A Tensor states its shape and dtype and carries its elements either as raw little-endian float32 ``data``
bytes (the default: one memcpy each way, see ``clients/bench.py`` for the figures) or as a packed
``repeated float values`` list (readable when a person types requests in grpcurl's JSON). The server
answers in the encoding of the request.
"""

from __future__ import annotations

import numpy as np

from nudge.v1 import nudge_pb2 as pb

ENCODINGS = ("data", "values")
"""How a tensor's elements travel: raw bytes (``data``) or a packed float list (``values``)."""

_LE_FLOAT32 = np.dtype("<f4")


class TensorError(ValueError):
    """An array cannot be sent, or a received Tensor does not hold what its shape says."""


def to_tensor(array, encoding: str = "data") -> pb.Tensor:
    """Any array-like of numbers -> a float32 Tensor with its shape, in ``encoding``."""
    if encoding not in ENCODINGS:
        raise TensorError(f"unknown tensor encoding {encoding!r}; expected one of {ENCODINGS}")
    try:
        arr = np.ascontiguousarray(array, dtype=_LE_FLOAT32)
    except (TypeError, ValueError) as e:
        raise TensorError(f"cannot read the input as a float32 array: {e}") from None
    t = pb.Tensor(shape=arr.shape, dtype=pb.DTYPE_FLOAT32)
    if encoding == "data":
        t.data = arr.tobytes()
    else:
        # tolist() hands protobuf Python floats in one go; extending with numpy scalars is ~20x slower
        t.values.extend(arr.ravel().tolist())
    return t


def from_tensor(t: pb.Tensor) -> np.ndarray:
    """A float32 Tensor -> a read-only float32 array of its stated shape."""
    if t.dtype not in (pb.DTYPE_FLOAT32, pb.DTYPE_UNSPECIFIED):
        # a newer server may send a dtype this build has no name for
        name = {v.number: v.name for v in pb.DType.DESCRIPTOR.values}.get(t.dtype, str(t.dtype))
        raise TensorError(f"tensor has dtype {name}; this client reads DTYPE_FLOAT32")
    shape = tuple(int(d) for d in t.shape)
    count = int(np.prod(shape, dtype=np.int64))
    if t.data and len(t.values):
        raise TensorError("tensor sets both data and values; expected exactly one")
    if t.data:
        if len(t.data) != 4 * count:
            raise TensorError(f"tensor of shape {shape} needs {4 * count} data bytes, got {len(t.data)}")
        arr = np.frombuffer(t.data, dtype=_LE_FLOAT32)
    else:
        if len(t.values) != count:
            raise TensorError(f"tensor of shape {shape} needs {count} values, got {len(t.values)}")
        arr = np.asarray(t.values, dtype=_LE_FLOAT32)
        arr.setflags(write=False)
    try:
        arr = arr.reshape(shape)  # (count,) -> shape
    except ValueError as e:  # more dimensions than numpy allows (64)
        raise TensorError(f"tensor of shape {shape} cannot be read: {e}") from None
    # astype keeps native byte order for callers on big-endian hosts
    return arr.astype(np.float32, copy=False)
