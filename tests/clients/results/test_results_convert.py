"""The helpers every result module shares: unset wire fields read as None, and results -> JSON."""

from __future__ import annotations

import dataclasses
import json

import numpy as np

from clients.arrays import to_tensor
from clients.results.convert import as_json, decoding, point2, recording, tensor
from nudge.v1 import nudge_pb2 as pb


def test_unset_fields_read_as_none():
    v = pb.Verification()
    assert point2(v, "realized_final") is None and tensor(v, "realized") is None
    assert recording(pb.AdjustResponse()) is None


def test_set_fields_read_as_values():
    v = pb.Verification(realized_final=pb.Point2(x=0.0, y=-0.5), realized=to_tensor(np.ones((3, 2))))
    assert point2(v, "realized_final") == (0.0, -0.5)
    r = tensor(v, "realized")
    assert r.shape == (3, 2) and r.dtype == np.float32
    assert recording(pb.AdjustResponse(recording="adjust/a.rrd")) == "adjust/a.rrd"


def test_a_server_that_does_not_name_its_decoding_decoded_plainly():
    assert decoding(pb.AdjustResponse()) == "plain"
    assert decoding(pb.AdjustResponse(decoding=pb.DECODING_ANCHORED)) == "anchored"
    assert decoding(pb.ExtrapolateResponse(decoding=pb.DECODING_PLAIN)) == "plain"


def test_as_json_gives_plain_values():
    @dataclasses.dataclass(frozen=True)
    class Inner:
        a: np.ndarray
        n: np.float32

    value = {"x": (Inner(np.arange(4, dtype=np.float32).reshape(2, 2), np.float32(0.5)), None), 3: [True, "s"]}
    out = as_json(value)
    assert out == {"x": [{"a": [[0.0, 1.0], [2.0, 3.0]], "n": 0.5}, None], "3": [True, "s"]}
    assert json.loads(json.dumps(out)) == out
