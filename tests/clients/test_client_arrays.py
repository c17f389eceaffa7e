import numpy as np
import pytest

from clients.arrays import TensorError, from_tensor, to_tensor
from nudge.v1 import nudge_pb2 as pb


@pytest.mark.parametrize("encoding", ["data", "values"])
@pytest.mark.parametrize("shape", [(51, 4), (3, 61, 2), (32,)])
def test_round_trip_keeps_shape_and_values(encoding, shape):
    a = np.random.default_rng(0).normal(size=shape).astype(np.float32)
    t = pb.Tensor.FromString(to_tensor(a, encoding).SerializeToString())
    assert list(t.shape) == list(shape) and t.dtype == pb.DTYPE_FLOAT32
    assert (len(t.data) > 0) == (encoding == "data") and (len(t.values) > 0) == (encoding == "values")
    b = from_tensor(t)
    assert b.dtype == np.float32 and b.shape == shape
    np.testing.assert_array_equal(a, b)


def test_data_is_little_endian_float32():
    t = to_tensor(np.array([1.0, -2.5], dtype=">f8"))
    assert t.data == np.array([1.0, -2.5], "<f4").tobytes()


def test_results_are_read_only():
    b = from_tensor(to_tensor(np.ones((2, 2))))
    with pytest.raises(ValueError):
        b[0, 0] = 3.0


@pytest.mark.parametrize("bad, message", [
    (pb.Tensor(shape=[2, 2], dtype=pb.DTYPE_FLOAT32, data=b"\0" * 12), "but `data` holds 12 bytes"),
    (pb.Tensor(shape=[3], dtype=pb.DTYPE_FLOAT32, values=[1.0]), "but holds 1 values"),
    (pb.Tensor(shape=[1], dtype=pb.DTYPE_FLOAT32, data=b"\0" * 4, values=[1.0]), "both `data` and `values`"),
    (pb.Tensor(shape=[1], dtype=7, data=b"\0" * 4), "dtype"),
    (pb.Tensor(shape=[1] * 70, dtype=pb.DTYPE_FLOAT32, data=b"\0" * 4), "declares 70 dimensions"),
])
def test_malformed_tensors_are_named(bad, message):
    with pytest.raises(TensorError, match=message):
        from_tensor(bad)


def test_unreadable_input_and_unknown_encoding():
    with pytest.raises(TensorError, match="float32"):
        to_tensor([[1.0, 2.0], [3.0]])
    with pytest.raises(TensorError, match="encoding"):
        to_tensor([1.0], "json")
