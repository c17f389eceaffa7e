"""Protobuf <-> numpy for the wire types of ``nudge.v1``.

A :class:`Tensor` carries its shape and dtype and exactly one payload: ``data`` (raw little-endian float32,
read with ``np.frombuffer``, no copy) or ``values`` (packed floats, readable in grpcurl's JSON). Anything
else is an :class:`InvalidInput` saying what was expected. Answers use the encoding of the request.
"""

from __future__ import annotations

import math

import numpy as np

from nudge.errors import InvalidInput
from nudge.v1 import nudge_pb2 as pb

FLOAT32 = np.dtype("<f4")
MAX_DIMS = 8
"""Most dimensions a request Tensor may declare: far above any served shape, and numpy refuses more than 64."""
DTYPE_NAMES = {v.number: v.name for v in pb.DType.DESCRIPTOR.values}


def to_array(t: pb.Tensor, what: str, expected: tuple) -> np.ndarray:
    """Tensor -> float32 array of the shape it declares. ``expected`` only words the errors."""
    shape = tuple(t.shape)
    data = t.data  # read once: each read of a bytes field makes a new bytes object
    n_data = len(data)
    if (n_data and shape and len(shape) <= MAX_DIMS and t.dtype == pb.DTYPE_FLOAT32 and n_data == 4 * math.prod(shape)
            and not t.values):
        return np.frombuffer(data, FLOAT32).reshape(shape)  # the fast path; everything else is checked below
    n_values = len(t.values)
    want = (f"expected shape {list(expected)} float32, as little-endian bytes in `data` (dtype DTYPE_FLOAT32) "
            f"or as `values`")
    if n_data and n_values:
        raise InvalidInput(f"{what} sets both `data` and `values`; set exactly one: {want}")
    if not shape:
        raise InvalidInput(f"{what} is empty or has no shape; {want}")
    if len(shape) > MAX_DIMS:
        raise InvalidInput(f"{what} declares {len(shape)} dimensions; at most {MAX_DIMS}, {want}")
    if min(shape) < 0:
        raise InvalidInput(f"{what} has negative dimensions {list(shape)}; {want}")
    dtype = t.dtype
    if dtype != pb.DTYPE_FLOAT32 and (n_data or dtype != pb.DTYPE_UNSPECIFIED):
        raise InvalidInput(f"{what} has dtype {DTYPE_NAMES.get(dtype, dtype)}; {want}")
    size = math.prod(shape)
    if size == 0:
        raise InvalidInput(f"{what} is empty (shape {list(shape)}); {want}")
    if n_data:
        raise InvalidInput(f"{what} declares shape {list(shape)} ({size} floats, {4 * size} bytes) but `data` "
                           f"holds {n_data} bytes; {want}")
    if n_values != size:
        raise InvalidInput(f"{what} declares shape {list(shape)} ({size} floats) but holds {n_values} values; {want}")
    return np.array(t.values, np.float32).reshape(shape)


def uses_values(t: pb.Tensor) -> bool:
    return len(t.values) > 0


def fill(t: pb.Tensor, a: np.ndarray, values: bool = False) -> pb.Tensor:
    """Write array ``a`` into the (empty) Tensor field ``t`` in place, as `values` when ``values`` else as
    raw bytes; in place because building a Tensor and assigning it would copy it once more."""
    t.shape.extend(a.shape)
    t.dtype = pb.DTYPE_FLOAT32
    if values:
        t.values.extend(np.asarray(a, np.float32).ravel().tolist())
    else:
        t.data = np.asarray(a, FLOAT32).tobytes()
    return t


def to_tensor(a: np.ndarray, values: bool = False) -> pb.Tensor:
    """Array -> a new Tensor (see :func:`fill`)."""
    return fill(pb.Tensor(), a, values)


def point2(xy) -> pb.Point2:
    return pb.Point2(x=float(xy[0]), y=float(xy[1]))


def parsed(fb) -> pb.ParsedFeedback:
    """core.Feedback -> ParsedFeedback."""
    return pb.ParsedFeedback(text=fb.text, words=[pb.GroupWord(group=g, word=w) for g, w in fb.words])


def fill_verification(out: pb.Verification, v, values: bool = False) -> pb.Verification:
    """service.verify.Verification -> the (empty) wire message ``out``, in place; fields the check does not
    produce stay unset."""
    out.passed, out.summary, out.direction_ok = bool(v.passed), v.summary, bool(v.direction_ok)
    out.illegal_steps.extend(int(i) for i in v.illegal_steps or ())
    out.off_grid_states.extend(int(i) for i in v.off_grid_states or ())
    fill(out.realized, v.realized, values)
    if v.actions is not None:
        fill(out.actions, v.actions, values)
    for name in ("tracking_rmse", "angle_deg", "angle_threshold_deg"):
        if getattr(v, name) is not None:
            setattr(out, name, float(getattr(v, name)))
    for name in ("decoded_final", "realized_final", "original_final", "realized_change", "requested_direction"):
        if getattr(v, name) is not None:
            xy = getattr(v, name)
            point = getattr(out, name)
            point.x, point.y = float(xy[0]), float(xy[1])
    return out
