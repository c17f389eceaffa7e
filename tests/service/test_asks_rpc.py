"""Structured asks over a socket: Adjust and Extrapolate take one instead of text, every answer says what
was asked in display units, a sized ask's realization is judged against the ask (by hand here, from the
answer's own final positions), and bad asks are refused naming what was expected."""

from __future__ import annotations

import math

import grpc
import numpy as np
import pytest

from nudge.v1 import nudge_pb2 as pb
from tests.support.rpc import TIMEOUT, example, rpc_error, stub, tensor


def adjust(server, domain="reacher", **kw):
    return stub(server).Adjust(pb.AdjustRequest(domain=domain, trajectory=tensor(example(domain)), **kw),
                               timeout=TIMEOUT)


def test_info_states_units_tolerances_and_one_steps_size(server):
    info = {d.name: d for d in stub(server).Info(pb.InfoRequest(), timeout=TIMEOUT).domains}
    r, n = info["reacher"], info["nav2d"]
    assert (r.display_unit, r.display_scale, r.plane_point) == ("cm", 100.0, "fingertip")
    assert (n.display_unit, n.plane_point, n.whole_units) == ("cells", "agent", True)
    assert (r.length_tolerance_fraction, r.length_tolerance_min, r.direction_tolerance_deg) == (0.15, 0.5, 10.0)
    assert n.length_tolerance_fraction == n.direction_tolerance_deg == 0.0
    # eight directions of 5 cm each on the reacher (the data's step), four of one cell on the grid
    assert len(r.step_sizes) == 8 and {s.nominal for s in r.step_sizes} == {5.0}
    assert all(math.isfinite(s.decoded_median) and s.decoded_median > 0 for s in r.step_sizes)
    assert len(n.step_sizes) == 4 and {s.nominal for s in n.step_sizes} == {1.0}


def test_a_text_answer_carries_the_ask_it_executes(server):
    a = adjust(server, feedback="move 2 cm to the left").reading.ask
    assert (a.dx, a.dy, a.sized) == (-2.0, 0.0, True)
    u = adjust(server, feedback="move a bit to the left").reading.ask
    assert not u.sized and u.steps == 0.5 and (u.dx, u.dy) == (-2.5, 0.0)  # half of the data's 5 cm step


def test_a_sized_ask_is_judged_against_the_ask_itself(server):
    r = adjust(server, ask=pb.Ask(dx=2.0, dy=-1.0, sized=True), verify=True)
    v, z = r.verification, r.realization
    assert v.sized and (v.asked_change.x, v.asked_change.y) == pytest.approx((0.02, -0.01))
    assert z.iterations >= 1 and z.seconds > 0 and (z.asked.x, z.asked.y) == pytest.approx((2.0, -1.0))
    # the rule by hand, from the answer's own final positions (metres)
    change = np.array([v.realized_final.x - v.original_final.x, v.realized_final.y - v.original_final.y])
    asked = np.array([0.02, -0.01])
    length_ok = abs(np.linalg.norm(change) - np.linalg.norm(asked)) <= max(0.15 * np.linalg.norm(asked), 0.005)
    cos = change @ asked / (np.linalg.norm(change) * np.linalg.norm(asked)) if change.any() else -1.0
    angle_ok = math.degrees(math.acos(max(-1.0, min(1.0, cos)))) <= 10.0
    assert v.size_ok == length_ok
    assert v.passed == (length_ok and angle_ok and v.tracking_rmse <= 0.05) == z.met
    assert (z.realized.x, z.realized.y) == pytest.approx(tuple(change * 100), abs=1e-6)


def test_an_ask_beyond_the_walls_names_the_most_this_start_allows(server):
    tau = example("nav2d")
    top = int(round((1.0 - float(tau[-1, 1])) * 30))  # cells from the final cell to the top wall
    r = adjust(server, "nav2d", ask=pb.Ask(dx=0, dy=top + 5, sized=True), verify=True)
    assert not r.realization.met and not r.verification.passed
    assert f"at most {top} cells up" in r.realization.limit
    assert (r.realization.closest.x, r.realization.closest.y) == (0.0, float(top))


def test_describe_answers_with_the_measured_change_in_units(server):
    before, after = example("reacher", "before"), example("reacher", "after")
    r = stub(server).Describe(pb.DescribeRequest(before=tensor(before), after=tensor(after)), timeout=TIMEOUT)

    def tip(t):  # forward kinematics by hand: links of 0.1 and 0.11 m
        a, b = float(t[-1, 0]), float(t[-1, 1])
        return np.array([0.1 * math.cos(a) + 0.11 * math.cos(a + b), 0.1 * math.sin(a) + 0.11 * math.sin(a + b)])

    change = (tip(after) - tip(before)) * 100
    assert r.change.sized and (r.change.dx, r.change.dy) == pytest.approx(tuple(change), abs=1e-4)
    assert r.sized_text.endswith(f"by about {np.linalg.norm(change):.1f} cm")
    # it goes back into Adjust as an ask
    again = adjust(server, ask=r.change)
    assert (again.reading.ask.dx, again.reading.ask.dy) == pytest.approx(tuple(change), abs=1e-4)


def test_extrapolate_judges_each_lambda_against_lambda_times_the_ask(server):
    r = stub(server).Extrapolate(pb.ExtrapolateRequest(trajectory=tensor(example()), ask=pb.Ask(dx=1.0, sized=True),
                                                       lambdas=[1.0, 2.0], verify=True), timeout=TIMEOUT)
    assert [(s.verification.asked_change.x, s.verification.asked_change.y) for s in r.steps] == [
        pytest.approx((0.01, 0.0)), pytest.approx((0.02, 0.0))]


BAD_ASKS = [
    (dict(ask=pb.Ask(dx=float("nan"), sized=True)), "finite"),
    (dict(ask=pb.Ask(dx=1e9, sized=True)), "<= 1000"),
    (dict(ask=pb.Ask(dx=1.0), feedback="move left"), "both feedback text and a structured ask"),
    (dict(ask=pb.Ask(), ), "needs a direction"),
]


@pytest.mark.parametrize("kw,needle", BAD_ASKS, ids=["nan", "huge", "both", "no-direction"])
def test_bad_asks_are_invalid_argument_naming_what_was_expected(server, kw, needle):
    e = rpc_error(stub(server).Adjust, pb.AdjustRequest(trajectory=tensor(example()), **kw))
    assert e.code() == grpc.StatusCode.INVALID_ARGUMENT and needle in e.details()


def test_a_fraction_of_a_cell_is_refused_on_the_grid(server):
    e = rpc_error(stub(server).Adjust, pb.AdjustRequest(domain="nav2d", trajectory=tensor(example("nav2d")),
                                                        ask=pb.Ask(dx=2.5, sized=True)))
    assert e.code() == grpc.StatusCode.INVALID_ARGUMENT and "whole cells" in e.details()


def test_strict_refuses_a_reading_that_was_not_exact(server):
    # the grammar reads this word for word: strict takes it
    assert adjust(server, feedback="move 2 cm to the left", strict=True).reading.exact
    # an unknown word passed over to find the direction words: strict refuses it, naming the reading
    e = rpc_error(stub(server).Adjust, pb.AdjustRequest(trajectory=tensor(example()), feedback="zorble it left",
                                                        strict=True))
    assert e.code() == grpc.StatusCode.INVALID_ARGUMENT and "strict" in e.details() and "move left" in e.details()


def test_a_batch_does_not_take_an_ask(server):
    batch = np.stack([example(), example()])
    e = rpc_error(stub(server).Adjust, pb.AdjustRequest(trajectory=tensor(batch), feedback="move left",
                                                        ask=pb.Ask(dx=1, sized=True)))
    assert e.code() == grpc.StatusCode.INVALID_ARGUMENT and "single trajectory" in e.details()

