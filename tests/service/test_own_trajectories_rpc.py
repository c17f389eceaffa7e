"""A caller's own trajectories over a socket: any length, rate and unit with input_layout, answered in the
model's layout with an input_report; refused with INVALID_ARGUMENT naming why; old callers unaffected."""

from __future__ import annotations

import grpc
import numpy as np
import pytest

from nudge.domains import REACHER
from nudge.resampling import hermite
from nudge.v1 import nudge_pb2 as pb
from tests.support.rpc import TIMEOUT, array, example, rpc_error, stub, tensor

INVALID = grpc.StatusCode.INVALID_ARGUMENT


def fine(x: np.ndarray) -> np.ndarray:
    """The reacher example at 100 Hz: 101 states 0.01 s apart, on the cubic through its own states and rates."""
    return hermite(x, 0.02, np.arange(101) * 0.01, REACHER.layout).astype(np.float32)


def adjust(trajectory, layout: pb.InputLayout | None = None, domain: str = "reacher", feedback: str = "reach higher",
           **kw) -> pb.AdjustRequest:
    req = pb.AdjustRequest(domain=domain, trajectory=tensor(trajectory), feedback=feedback, **kw)
    if layout is not None:
        req.input_layout.CopyFrom(layout)
    return req


def test_a_100_hz_episode_is_resampled_and_answered_as_the_model_would(server):
    s = stub(server)
    x = example()
    plain = s.Adjust(adjust(x, verify=True), timeout=TIMEOUT)
    own = s.Adjust(adjust(fine(x), pb.InputLayout(dt=0.01), verify=True), timeout=TIMEOUT)
    assert not plain.HasField("input_report")  # an old caller's answer holds nothing new
    r = own.input_report
    assert (r.states, r.dt, r.model_states, r.model_dt) == (101, pytest.approx(0.01), 51, pytest.approx(0.02))
    assert "resampled from 101 states at 0.01 s (1 s) to the model's 51 states at 0.02 s (1 s)" in r.note
    # the resampled input is the example itself (the spline passes through its states), so is the answer
    np.testing.assert_allclose(array(own.trajectory), array(plain.trajectory), atol=1e-5)
    assert array(own.trajectory).shape == (51, 4) and own.verification.passed == plain.verification.passed


def test_the_model_layout_with_input_layout_changes_nothing(server):
    s = stub(server)
    x = example()
    plain = s.Adjust(adjust(x), timeout=TIMEOUT)
    own = s.Adjust(adjust(x, pb.InputLayout()), timeout=TIMEOUT)
    np.testing.assert_array_equal(array(own.trajectory), array(plain.trajectory))
    assert own.HasField("input_report") and own.input_report.note == ""


def test_nav2d_in_cells(server):
    s = stub(server)
    x = example("nav2d")
    plain = s.Adjust(adjust(x, domain="nav2d", feedback="move 3 right"), timeout=TIMEOUT)
    cells = s.Adjust(adjust(x * 30, pb.InputLayout(unit="cells"), domain="nav2d", feedback="move 3 right"),
                     timeout=TIMEOUT)
    np.testing.assert_allclose(array(cells.trajectory), array(plain.trajectory), atol=1e-6)
    assert "from cells to arena" in cells.input_report.note and cells.input_report.unit == "cells"


def test_describe_a_pair_of_different_lengths(server):
    s = stub(server)
    before, after = example(), example("reacher", "after")
    plain = s.Describe(pb.DescribeRequest(before=tensor(before), after=tensor(after)), timeout=TIMEOUT)
    req = pb.DescribeRequest(before=tensor(fine(before)), after=tensor(after[::2]),
                             input_layout=pb.InputLayout(dt=0.01))
    e = rpc_error(s.Describe, req)  # `after` sent every other state is 0.04 s apart, not the stated 0.01
    assert e.code() == INVALID and "after: its states change as if they were 0.04" in e.details()
    req = pb.DescribeRequest(before=tensor(fine(before)), after=tensor(fine(after)), input_layout=pb.InputLayout(dt=0.01))
    own = s.Describe(req, timeout=TIMEOUT)
    assert own.text == plain.text and own.input_report.states == 101


def test_a_batch_takes_one_layout_for_all_its_items(server):
    s = stub(server)
    x = np.stack([fine(example()), fine(example("reacher", "after"))])
    own = s.Adjust(pb.AdjustRequest(trajectory=tensor(x), feedback="move left", input_layout=pb.InputLayout(dt=0.01)),
                   timeout=TIMEOUT)
    assert len(own.items) == 2 and "101 states" in own.input_report.note
    assert all(array(i.trajectory).shape == (51, 4) for i in own.items)


def test_info_states_the_units_periods_and_rules(server):
    info = stub(server).Info(pb.InfoRequest(), timeout=TIMEOUT)
    d = {x.name: x for x in info.domains}
    theta1 = d["reacher"].state_fields[0]
    assert theta1.period == pytest.approx(2 * np.pi) and theta1.wrap_limit == pytest.approx(3.4)
    assert d["reacher"].input_rules.continuous and d["reacher"].input_rules.max_dt == pytest.approx(0.05)
    x = d["nav2d"].state_fields[0]
    assert [(u.name, u.per_field_unit) for u in x.input_units] == [("cells", 30.0)]
    assert not d["nav2d"].input_rules.continuous


REFUSED = {
    # name: (request, substrings of the message)
    "one state": (adjust(example()[:1], pb.InputLayout(dt=0.02)), ["holds 1 state", "at least 2"]),
    "too coarse": (adjust(example()[::10], pb.InputLayout(dt=0.2)), ["0.2 s apart are too coarse", "0.05 s"]),
    "non-finite": (adjust(np.where(np.arange(404).reshape(101, 4) == 41, np.nan, fine(example())),
                          pb.InputLayout(dt=0.01)), ["non-finite", "state 10", "theta2"]),
    "long way round": (adjust(np.column_stack([4 * np.arange(51) * 0.02, np.zeros((51, 1)), np.full((51, 1), 4.0),
                                               np.zeros((51, 1))]).astype(np.float32), pb.InputLayout()),
                       ["long way round", "±3.4 rad"]),
    "unknown unit": (adjust(example(), pb.InputLayout(unit="deg")), ["'deg'", "['rad', 'rad/s']"]),
    "still moving when cut short": (adjust(example()[:10], pb.InputLayout()), ["short of the model's 1 s",
                                                                               "still moving"]),
    "nav2d at another dt": (adjust(example("nav2d"), pb.InputLayout(dt=0.5), domain="nav2d", feedback="stay"),
                            ["one move apart"]),
}


@pytest.mark.parametrize("name", sorted(REFUSED))
def test_refusals_name_why(server, name):
    request, words = REFUSED[name]
    e = rpc_error(stub(server).Adjust, request)
    assert e.code() == INVALID, e.details()
    for w in words:
        assert w in e.details(), (w, e.details())


def test_input_layout_with_a_conversation_is_refused(server):
    x = example()
    req = adjust(x, pb.InputLayout(dt=0.02), conversation=pb.Conversation(start=tensor(x)))
    e = rpc_error(stub(server).Adjust, req)
    assert e.code() == INVALID and "does not go with a `conversation`" in e.details()


def test_old_callers_still_get_the_shape_error_and_the_server_keeps_serving(server):
    s = stub(server)
    e = rpc_error(s.Adjust, adjust(fine(example())))
    assert e.code() == INVALID and "(101, 4)" in e.details() and "expected (51, 4)" in e.details()
    assert "states its input_layout (dt, unit)" in e.details()  # and how to send it
    assert s.Adjust(adjust(example()), timeout=TIMEOUT).trajectory.shape == [51, 4]


def test_encode_and_extrapolate_take_it_too(server):
    s = stub(server)
    x = example()
    enc = s.Encode(pb.EncodeRequest(trajectory=tensor(fine(x)), input_layout=pb.InputLayout(dt=0.01)), timeout=TIMEOUT)
    plain = s.Encode(pb.EncodeRequest(trajectory=tensor(x)), timeout=TIMEOUT)
    np.testing.assert_allclose(array(enc.embedding), array(plain.embedding), atol=1e-4)
    ext = s.Extrapolate(pb.ExtrapolateRequest(trajectory=tensor(fine(x)), feedback="move right", lambdas=[0, 1],
                                              input_layout=pb.InputLayout(dt=0.01)), timeout=TIMEOUT)
    assert len(ext.steps) == 2 and "101 states" in ext.input_report.note
