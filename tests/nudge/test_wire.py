"""nudge/wire.py, the one Tensor <-> numpy codec: round trips, and every malformed Tensor named."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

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


def test_eight_dimensions_are_read_and_nine_are_not():
    assert wire.MAX_DIMS == 8
    a = np.arange(2.0 ** 8, dtype=np.float32).reshape((2,) * 8)
    for values in (False, True):
        np.testing.assert_array_equal(wire.to_array(wire.to_tensor(a, values)), a)
        with pytest.raises(wire.WireError, match="declares 9 dimensions; at most 8"):
            wire.to_array(wire.to_tensor(a[None], values))


def test_a_payload_one_float_short_or_long_is_refused():
    for n in (11, 13):
        with pytest.raises(wire.WireError, match=f"holds {4 * n} bytes"):
            wire.to_array(pb.Tensor(shape=[3, 4], dtype=F32, data=b"\0" * (4 * n)))
        with pytest.raises(wire.WireError, match=f"holds {n} values"):
            wire.to_array(pb.Tensor(shape=[3, 4], dtype=F32, values=[0.0] * n))


def test_two_negative_dimensions_are_not_a_positive_size():
    with pytest.raises(wire.WireError, match=r"negative dimensions \[-51, -4\]"):
        wire.to_array(pb.Tensor(shape=[-51, -4], dtype=F32, data=b"\0" * 4 * 204))


any_valid = hnp.arrays(np.float32, hnp.array_shapes(min_dims=1, max_dims=wire.MAX_DIMS, min_side=1, max_side=3),
                       elements=st.floats(width=32, allow_nan=True, allow_infinity=True))


@settings(max_examples=40, deadline=None)
@given(a=any_valid, values=st.booleans())
def test_any_valid_tensor_round_trips(a, values):
    t = pb.Tensor.FromString(wire.to_tensor(a, values).SerializeToString())
    b = wire.to_array(t)
    assert b.shape == a.shape and b.dtype == np.float32 and not b.flags.writeable
    np.testing.assert_array_equal(b, a)  # NaN where NaN
    np.testing.assert_array_equal(np.signbit(b), np.signbit(a))  # -0.0 stays -0.0
    if not values:  # raw bytes: bit for bit
        assert b.tobytes() == a.astype("<f4").tobytes()


def test_one_value_is_values_and_the_default_encoding_is_bytes():
    one = wire.to_tensor(np.array([2.5], np.float32), values=True)
    assert wire.uses_values(one) and not wire.uses_values(wire.to_tensor(np.array([2.5])))
    t = wire.to_tensor(np.array([[1.0, 2.0]]))
    assert t.data == np.array([1.0, 2.0], "<f4").tobytes() and len(t.values) == 0
    a = wire.to_array(pb.Tensor(shape=[1, 2], values=[1.0, 2.0]))
    assert a.dtype == np.float32 and a.shape == (1, 2) and not a.flags.writeable


def test_fill_writes_bytes_unless_asked_for_values():
    t = pb.Tensor()
    assert wire.fill(t, np.array([[1.0, 2.0]], np.float32)) is t
    assert t.data == np.array([1.0, 2.0], "<f4").tobytes() and len(t.values) == 0 and list(t.shape) == [1, 2]
    v = wire.fill(pb.Tensor(), np.array([3.0]), values=True)
    assert list(v.values) == [3.0] and v.data == b"" and v.dtype == pb.DTYPE_FLOAT32


def test_an_unnamed_tensor_with_no_expected_shape_is_worded_plainly():
    with pytest.raises(wire.WireError) as e:
        wire.to_array(pb.Tensor(shape=[3], dtype=F32, values=[1.0]))
    assert str(e.value) == ("tensor declares shape [3] (3 floats) but holds 1 values; expected float32, as "
                            "little-endian bytes in `data` (dtype DTYPE_FLOAT32) or as `values`")
