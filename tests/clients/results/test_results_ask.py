"""The structured ask as the client reports it, from hand-built wire messages: the ask a reading will
execute, how a sized ask was realized, what Describe measured, Info's units, step sizes and tolerances, the
verdict on a sized ask; and what an answer from a server from before asks converts to."""

from __future__ import annotations

import numpy as np

from clients.arrays import to_tensor
from clients.results import as_json
from clients.results.adjust import adjust_of
from clients.results.ask import Ask, LabelLambda, Realization, StepSize, ask_in, ask_of, realization_of
from clients.results.describe import describe_of
from clients.results.info import info_of
from clients.results.reading import reading_of
from clients.results.verification import verification_of
from nudge.v1 import nudge_pb2 as pb


def answer(message, **fields):
    """An Adjust or Describe answer with its tensors set (the converters read them)."""
    t, p = to_tensor(np.zeros((5, 4))), to_tensor(np.zeros(3))
    tensors = dict(trajectory=t, point_before=p, point_after=p) if message is pb.AdjustResponse else \
        dict(point_before=p, point_after=p)
    return message(domain="reacher", **tensors, **fields)


def part(label: str, lam: float) -> pb.LabelLambda:
    p = pb.LabelLambda(label_text=label)
    setattr(p, "lambda", lam)
    return p


def realization() -> pb.Realization:
    return pb.Realization(met=True, iterations=2, seconds=0.25,
                          parts=[part("move left", 0.375), part("move down", 0.125)],
                          asked=pb.Point2(x=-2.0, y=-1.0), realized=pb.Point2(x=-1.875, y=-0.875),
                          closest=pb.Point2(x=-2.0, y=-1.0), limit="",
                          summary="asked 2.0 cm left and 1.0 cm down, realized 1.9 cm left and 0.9 cm down")


def test_an_ask_and_its_helpers():
    assert ask_of(pb.Ask(dx=-2.0, dy=0.5, sized=True, steps=1.0)) == Ask(-2.0, 0.5, True, 1.0)
    assert ask_of(pb.Ask(dx=0.0, dy=2.5, sized=False, steps=0.5)) == Ask(0.0, 2.5, False, 0.5)
    assert Ask.change(3, -4) == Ask(3.0, -4.0, True, 1.0) and Ask.change(3, -4).length == 5.0
    assert Ask.direction(0, 1, steps=2) == Ask(0.0, 1.0, False, 2.0)
    assert ask_in(pb.DescribeResponse(), "change") is None


def test_a_realization_in_display_units():
    z = realization_of(realization())
    assert isinstance(z, Realization)
    assert (z.met, z.iterations, z.seconds, z.limit) == (True, 2, 0.25, "")
    assert z.parts == (LabelLambda("move left", 0.375), LabelLambda("move down", 0.125))
    assert (z.asked, z.realized, z.closest) == ((-2.0, -1.0), (-1.875, -0.875), (-2.0, -1.0))
    assert z.summary.startswith("asked 2.0 cm left")


def test_a_reading_says_what_it_executes_and_whether_it_was_exact():
    msg = pb.FeedbackReading(label_text="move left", path=pb.READING_PATH_RULES, confidence=1.0, exact=True,
                             ask=pb.Ask(dx=-2.0, sized=True, steps=1.0))
    r = reading_of(pb.AdjustResponse(reading=msg))
    assert (r.ask, r.exact, r.path) == (Ask(-2.0, 0.0, True, 1.0), True, "rules")
    asked = reading_of(pb.AdjustResponse(reading=pb.FeedbackReading(path=pb.READING_PATH_ASK)))
    assert asked.path == "ask" and asked.ask is None and not asked.exact


def test_adjust_carries_its_realization_only_for_a_sized_ask():
    assert adjust_of(answer(pb.AdjustResponse, realization=realization())).realization.iterations == 2
    assert adjust_of(answer(pb.AdjustResponse)).realization is None


def test_describe_carries_the_measured_change_and_its_words():
    r = describe_of(answer(pb.DescribeResponse, change=pb.Ask(dx=0.25, dy=4.75, sized=True, steps=1.0),
                           sized_text="reach higher by about 4.8 cm"))
    assert r.change == Ask(0.25, 4.75, True, 1.0) and r.sized_text == "reach higher by about 4.8 cm"
    older = describe_of(answer(pb.DescribeResponse))
    assert older.change is None and older.sized_text == ""


def test_a_sized_verdict():
    v = verification_of(pb.Verification(sized=True, asked_change=pb.Point2(x=-0.02, y=0.0), size_ok=False,
                                        length_tolerance=0.005, direction_tolerance_deg=10.0, saturated=True,
                                        limit="beyond the reach: at most 1.5 cm left from this start"))
    assert (v.sized, v.asked_change, v.size_ok, v.length_tolerance, v.direction_tolerance_deg, v.saturated) == \
        (True, (-0.02, 0.0), False, 0.005, 10.0, True)
    assert v.limit == "beyond the reach: at most 1.5 cm left from this start"
    unsized = verification_of(pb.Verification(passed=True))
    assert (unsized.sized, unsized.asked_change, unsized.size_ok, unsized.saturated, unsized.limit) == \
        (False, None, False, False, "")


def test_info_states_units_step_sizes_and_tolerances():
    reacher = pb.DomainInfo(name="reacher", display_unit="cm", display_scale=100.0, plane_point="fingertip",
                            step_sizes=[pb.StepSize(label_text="reach higher", nominal=5.0, decoded_median=4.5)],
                            length_tolerance_fraction=0.15, length_tolerance_min=0.5, direction_tolerance_deg=10.0)
    grid = pb.DomainInfo(name="nav2d", display_unit="cells", display_scale=30.0, plane_point="agent", whole_units=True)
    info = info_of(pb.InfoResponse(domains=[reacher, grid, pb.DomainInfo(name="older")]))
    r, n, older = info.domains
    assert (r.display_unit, r.display_scale, r.plane_point, r.whole_units) == ("cm", 100.0, "fingertip", False)
    assert r.step_sizes == (StepSize("reach higher", 5.0, 4.5),)
    assert (r.length_tolerance_fraction, r.length_tolerance_min, r.direction_tolerance_deg) == (0.15, 0.5, 10.0)
    # 15% of 10 cm, but never under 0.5 cm
    assert r.length_tolerance(10.0) == 1.5 and r.length_tolerance(2.0) == 0.5
    assert (n.display_unit, n.whole_units, n.length_tolerance(7.0)) == ("cells", True, 0.0)
    # a server from before asks states none of it
    assert (older.display_unit, older.display_scale, older.plane_point, older.step_sizes, older.whole_units) == \
        ("", 0.0, "", (), False)


def test_asks_turn_into_json():
    assert as_json(realization_of(realization()))["parts"] == [{"label_text": "move left", "lam": 0.375},
                                                               {"label_text": "move down", "lam": 0.125}]
    assert as_json(Ask.change(1, 2)) == {"dx": 1.0, "dy": 2.0, "sized": True, "steps": 1.0}
