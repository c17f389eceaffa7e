"""nudge/wire.py, the one Tensor <-> numpy codec: round trips, and every malformed Tensor named."""

import numpy as np
import pytest

from nudge import wire
from nudge.errors import InvalidInput
from nudge.v1 import nudge_pb2 as pb


@pytest.mark.parametrize("values", [False, True])
def test_round_trip_is_exact_and_read_only(values):
    a = np.random.default_rng(0).normal(size=(51, 4)).astype(np.float32)
    t = pb.Tensor.FromString(wire.to_tensor(a, values).SerializeToString())
    assert wire.uses_values(t) == values
    b = wire.to_array(t, "trajectory", (51, 4))
    np.testing.assert_array_equal(a, b)
    assert b.dtype == np.float32 and not b.flags.writeable


F32 = pb.DTYPE_FLOAT32


@pytest.mark.parametrize("t, message", [
    (pb.Tensor(shape=[1], dtype=F32, data=b"\0" * 4, values=[1.0]), "sets both `data` and `values`"),
    (pb.Tensor(dtype=F32, values=[1.0]), "has no shape"),
    (pb.Tensor(shape=[1] * 9, dtype=F32, data=b"\0" * 4), "declares 9 dimensions; at most 8"),
    (pb.Tensor(shape=[-1, 4], dtype=F32, values=[1.0]), "negative dimensions [-1, 4]"),
    (pb.Tensor(shape=[1], dtype=7, data=b"\0" * 4), "has dtype 7"),
    (pb.Tensor(shape=[1], data=b"\0" * 4), "has dtype DTYPE_UNSPECIFIED"),
    (pb.Tensor(shape=[0, 4], dtype=F32), "is empty (shape [0, 4])"),
    (pb.Tensor(shape=[2, 2], dtype=F32, data=b"\0" * 12), "(4 floats, 16 bytes) but `data` holds 12 bytes"),
    (pb.Tensor(shape=[3], dtype=F32, values=[1.0]), "(3 floats) but holds 1 values"),
])
def test_malformed_tensors_say_what_is_wrong_and_what_was_expected(t, message):
    with pytest.raises(wire.WireError) as e:
        wire.to_array(t, "trajectory", (51, 4))
    assert message in str(e.value) and str(e.value).startswith("trajectory ")
    assert "expected shape [51, 4] float32" in str(e.value)
    assert isinstance(e.value, InvalidInput)  # the server maps it to INVALID_ARGUMENT


def test_values_without_a_dtype_are_float32():
    # a person typing JSON in grpcurl may leave the dtype out; `values` are floats whatever it says
    np.testing.assert_array_equal(wire.to_array(pb.Tensor(shape=[2], values=[1.0, 2.0])), [1.0, 2.0])


def test_unreadable_arrays_are_wire_errors():
    with pytest.raises(wire.WireError, match="float32 array"):
        wire.to_tensor([[1.0, 2.0], [3.0]])


def test_data_is_little_endian_whatever_the_input_order():
    assert wire.to_tensor(np.array([1.0, -2.5], ">f8")).data == np.array([1.0, -2.5], "<f4").tobytes()


def test_every_executor_has_its_wire_enum():
    from nudge.domains.base import EXECUTORS

    assert set(wire.EXECUTORS) == set(EXECUTORS)
    assert {wire.EXECUTOR_NAMES[v] for v in wire.EXECUTORS.values()} == set(EXECUTORS)
    named = {v.number for v in pb.Executor.DESCRIPTOR.values} - {pb.EXECUTOR_UNSPECIFIED}
    assert set(wire.EXECUTORS.values()) == named  # every value the proto names is one a server sends
