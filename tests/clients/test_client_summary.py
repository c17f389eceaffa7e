"""The CLI's readable lines for structured asks, from hand-built results: what was asked (sized, unsized),
how a sized ask was realized (met, limited, outside tolerance), Describe's measured change, Info's units,
step sizes and tolerances; and what an older server's answers (no ask) leave out."""

from __future__ import annotations

import dataclasses

import numpy as np

from clients import results as R
from clients import summary
from clients.examples import example_trajectory


def reading(ask: R.Ask | None, label: str = "move left", path: str = "rules") -> R.FeedbackReading:
    return R.FeedbackReading(label_text=label, lam=1.0, size="plain", size_words=(), confidence=1.0, path=path,
                             clauses=(), notes=(), ask=ask, exact=True)


def realization(met: bool, realized=(-1.875, 0.0), iterations: int = 2, limit: str = "") -> R.Realization:
    return R.Realization(met=met, iterations=iterations, seconds=0.1, parts=(R.LabelLambda("move left", 0.4),),
                         asked=(-2.0, 0.0), realized=realized, closest=(-2.0, 0.0), limit=limit, summary="")


def adjusted(**fields) -> R.AdjustResult:
    tau = example_trajectory("reacher")
    return R.AdjustResult(domain="reacher", trajectory=tau, feedback=R.ParsedFeedback("move left", (("x", "left"),)),
                          point_before=np.zeros(3), point_after=np.ones(3), verification=None, recording=None,
                          **fields)


def rows(text: str) -> dict[str, str]:
    return dict(line.split(None, 1) for line in text.splitlines())


def test_what_was_asked():
    assert summary.asked_line(R.Ask.change(-2, 0), "move left", "reacher") == "2.0 cm left (sized)"
    assert summary.asked_line(R.Ask(0.0, 5.0, False, 1.0), "reach higher", "reacher") == \
        "reach higher: one step, about 5.0 cm (unsized)"
    assert summary.asked_line(R.Ask(-2.5, 0.0, False, 0.5), "move left", "reacher") == \
        "move left: 0.5 steps, about 2.5 cm (unsized)"
    assert summary.asked_line(R.Ask.change(3, -1), "move 3 right and 1 down", "nav2d") == \
        "3 cells right and 1 cell down (sized)"
    assert summary.asked_line(None, "move left", "reacher") == ""


def test_how_a_sized_ask_was_realized():
    assert summary.realization_line(realization(True), "reacher") == "1.9 cm left (met, 2 iterations)"
    assert summary.realization_line(realization(False, (-0.5, 0.0), 1), "reacher") == \
        "0.5 cm left (not met, 1 iteration: outside the tolerance)"
    assert summary.realization_line(realization(False, (2.0, 0.0), 6), "nav2d") == \
        "2 cells right (not met, 6 iterations: not the exact cells asked)"
    limited = realization(False, (0.0, 18.0), 3, "beyond the walls: at most 18 cells up from this start")
    assert summary.realization_line(limited, "nav2d") == \
        "18 cells up (not met, 3 iterations: beyond the walls: at most 18 cells up from this start)"


def test_adjust_shows_the_ask_and_its_realization_and_no_reading_of_no_text():
    text = summary.adjust_text(adjusted(reading=reading(R.Ask.change(-2, 0), path="ask"),
                                        realization=realization(True)), example_trajectory("reacher"))
    r = rows(text)
    assert r["asked"] == "2.0 cm left (sized)" and r["realized"] == "1.9 cm left (met, 2 iterations)"
    assert "read" not in r  # nothing was read: the request sent the ask
    text = summary.adjust_text(adjusted(reading=reading(R.Ask(-5.0, 0.0, False, 1.0))), example_trajectory("reacher"))
    assert rows(text)["asked"] == "move left: one step, about 5.0 cm (unsized)" and "realized" not in rows(text)


def test_an_older_servers_adjust_has_no_asked_row():
    r = rows(summary.adjust_text(adjusted(reading=reading(None)), example_trajectory("reacher")))
    assert "asked" not in r and "realized" not in r and r["verified"] == "not asked (--no-verify)"


def test_describe_shows_the_measured_change_as_an_ask_to_send():
    d = R.DescribeResult(domain="reacher", text="reach higher", feedback=R.ParsedFeedback("reach higher", ()),
                         distributions=(), confidence=0.5, point_before=np.zeros(3), point_after=np.ones(3),
                         recording=None, change=R.Ask(-0.04, 4.75, True, 1.0),
                         sized_text="reach higher by about 4.8 cm")
    r = rows(summary.describe_text(d))
    assert r["measured"] == "reach higher by about 4.8 cm"
    assert r["change"] == "4.8 cm up (adjust --dx 0.0 --dy 4.8 asks for it)"
    older = rows(summary.describe_text(dataclasses.replace(d, change=None, sized_text="")))
    assert "measured" not in older and "change" not in older


def domain(**fields) -> R.DomainInfo:
    return R.DomainInfo(name="reacher", description="", trajectory_length=51, dt=0.02, state_fields=(), word_groups=(),
                        example_feedback=(), model_version="", model_sha256="", embedding_dim=32, metrics={},
                        familiarity=None, **fields)


def test_info_shows_units_step_sizes_and_tolerances():
    d = domain(display_unit="cm", display_scale=100.0, plane_point="fingertip",
               step_sizes=(R.StepSize("reach higher", 5.0, 4.26), R.StepSize("move left", 5.0, 3.5)),
               length_tolerance_fraction=0.15, length_tolerance_min=0.5, direction_tolerance_deg=10.0)
    assert dict(summary.ask_rows(d)) == {
        "ask unit": "cm of the final fingertip (dx right, dy up; 100 per plane unit)",
        "one step": "5 cm each in the data; as decoded (median, cm): reach higher 4.3, move left 3.5",
        "sized asks": "met within max(15% of the asked length, 0.5 cm) and 10° of its direction"}
    grid = domain(display_unit="cells", display_scale=30.0, plane_point="agent", whole_units=True,
                  step_sizes=(R.StepSize("move 1 right", 1.0, 1.0), R.StepSize("move 1 up", 2.0, 1.5)))
    assert dict(summary.ask_rows(grid)) == {
        "ask unit": "cells of the final agent (dx right, dy up; 30 per plane unit; whole cells only)",
        "one step": "move 1 right 1, move 1 up 2 cells in the data; as decoded (median, cells): move 1 right 1.0, "
                    "move 1 up 1.5",
        "sized asks": "met exactly, in whole cells"}
    assert summary.ask_rows(domain()) == [("asks", "not stated (a server from before structured asks)")]
