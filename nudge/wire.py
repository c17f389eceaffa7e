"""The one codec between ``nudge.v1.Tensor`` and numpy, shared by the server, the client and the tests.

A :class:`Tensor` carries its shape and dtype and exactly one payload: ``data`` (raw little-endian float32,
read with ``np.frombuffer``, no copy) or ``values`` (packed floats, readable in grpcurl's JSON). Anything
else is a :class:`WireError` saying what was expected. Imports only numpy and the generated messages.
"""

from __future__ import annotations

import math

import numpy as np

from nudge.errors import InvalidInput
from nudge.v1 import nudge_pb2 as pb

FLOAT32 = np.dtype("<f4")
"""The one element type on the wire: little-endian float32, whatever the host's byte order."""
MAX_DIMS = 8
"""Most dimensions a Tensor may declare: far above any served shape, and numpy refuses more than 64."""
DTYPE_NAMES = {v.number: v.name for v in pb.DType.DESCRIPTOR.values}
"""DType number -> its name in the proto, for messages (a newer peer may send a number this build lacks)."""
DECODINGS = {"anchored": pb.DECODING_ANCHORED, "plain": pb.DECODING_PLAIN}
"""How Adjust and Extrapolate decode, by name and wire enum. DECODING_UNSPECIFIED is read by each side:
a request's means anchored (the default), a response's comes from a server older than the field (plain)."""
DECODING_NAMES = {v: k for k, v in DECODINGS.items()}
"""Decoding wire enum -> its name."""
EXECUTORS = {"mujoco": pb.EXECUTOR_MUJOCO, "identified-dynamics": pb.EXECUTOR_IDENTIFIED_DYNAMICS,
             "grid-walk": pb.EXECUTOR_GRID_WALK}
"""What executed a verified trajectory (``nudge.domains.base.EXECUTORS``, a Verification's ``executed_by``),
by name and wire enum. EXECUTOR_UNSPECIFIED comes from a server older than the field."""
EXECUTOR_NAMES = {v: k for k, v in EXECUTORS.items()}
"""Executor wire enum -> its name."""


class WireError(InvalidInput):
    """A Tensor does not hold what its shape and dtype say, or an array cannot be written as one."""


def to_array(t: pb.Tensor, what: str = "tensor", expected: tuple | None = None) -> np.ndarray:
    """Tensor -> read-only float32 array of the shape it declares. ``expected`` only words the errors."""
    shape = tuple(t.shape)
    data = t.data  # read once: each read of a bytes field makes a new bytes object
    n_data = len(data)
    # min(shape) > 0 first: two negative dimensions multiply to a positive size ([-51, -4] "matches" 204
    # floats), and numpy's reshape would then fail deep inside the call
    if (n_data and shape and len(shape) <= MAX_DIMS and min(shape) > 0 and t.dtype == pb.DTYPE_FLOAT32
            and n_data == 4 * math.prod(shape) and not t.values):
        return np.frombuffer(data, FLOAT32).reshape(shape)  # the fast path; everything else is checked below
    n_values = len(t.values)
    want = (f"expected {'' if expected is None else f'shape {list(expected)} '}float32, as little-endian bytes in "
            f"`data` (dtype DTYPE_FLOAT32) or as `values`")
    if n_data and n_values:
        raise WireError(f"{what} sets both `data` and `values`; set exactly one: {want}")
    if not shape:
        raise WireError(f"{what} is empty or has no shape; {want}")
    if len(shape) > MAX_DIMS:
        raise WireError(f"{what} declares {len(shape)} dimensions; at most {MAX_DIMS}, {want}")
    if min(shape) < 0:
        raise WireError(f"{what} has negative dimensions {list(shape)}; every dimension must be >= 1, {want}")
    dtype = t.dtype
    if dtype != pb.DTYPE_FLOAT32 and (n_data or dtype != pb.DTYPE_UNSPECIFIED):
        raise WireError(f"{what} has dtype {DTYPE_NAMES.get(dtype, dtype)}; {want}")
    size = math.prod(shape)
    if size == 0:
        raise WireError(f"{what} is empty (shape {list(shape)}); {want}")
    if n_data:
        raise WireError(f"{what} declares shape {list(shape)} ({size} floats, {4 * size} bytes) but `data` "
                        f"holds {n_data} bytes; {want}")
    if n_values != size:
        raise WireError(f"{what} declares shape {list(shape)} ({size} floats) but holds {n_values} values; {want}")
    a = np.array(t.values, np.float32).reshape(shape)
    a.setflags(write=False)  # read-only like the `data` path, so callers cannot tell the two apart
    return a


def uses_values(t: pb.Tensor) -> bool:
    """Whether ``t`` travelled as `values`: answers use the encoding of the request."""
    return len(t.values) > 0


def fill(t: pb.Tensor, a, values: bool = False) -> pb.Tensor:
    """Write array ``a`` into the (empty) Tensor field ``t`` in place, as `values` when ``values`` else as
    raw bytes; in place because building a Tensor and assigning it would copy it once more."""
    try:
        arr = np.ascontiguousarray(a, dtype=FLOAT32)
    except (TypeError, ValueError) as e:
        raise WireError(f"cannot read the input as a float32 array: {e}") from None
    return fill_data(fill_header(t, arr.shape), arr, values)


def fill_header(t: pb.Tensor, shape: tuple[int, ...]) -> pb.Tensor:
    """The (empty) Tensor ``t`` states ``shape`` and float32, and holds no data yet: the part a batch's answers
    share, built once and copied into each (:func:`fill_data` then writes one item's numbers)."""
    t.shape.extend(shape)
    t.dtype = pb.DTYPE_FLOAT32
    return t


def fill_data(t: pb.Tensor, a: np.ndarray, values: bool = False) -> pb.Tensor:
    """Array ``a``'s numbers into Tensor ``t`` whose header (:func:`fill_header`) already states ``a``'s shape
    (:func:`fill` is the two in turn)."""
    arr = np.asarray(a)
    if arr.dtype != FLOAT32:
        arr = arr.astype(FLOAT32)  # tobytes() writes C order whatever the strides
    if values:
        # tolist() hands protobuf Python floats in one go; extending with numpy scalars is ~20x slower
        t.values.extend(arr.ravel().tolist())
    else:
        t.data = arr.tobytes()
    return t


def to_tensor(a, values: bool = False) -> pb.Tensor:
    """Array -> a new Tensor (see :func:`fill`)."""
    return fill(pb.Tensor(), a, values)
