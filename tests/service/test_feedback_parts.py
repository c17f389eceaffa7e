"""A single answer's feedback parts come from a bounded table of already-built messages: the same fields as
built anew, for the Feedback they were built from only, and the table never grows past its limit."""

from __future__ import annotations

from dataclasses import replace

from nudge.v1 import nudge_pb2 as pb
from service import models
from service.engine import Engine
from service.transport import messages
from tests.support.rpc import example


def test_kept_parts_are_the_parts_built_anew_and_the_table_stays_bounded(artifacts):
    engine = Engine(models.load_all(artifacts))
    s = engine.served_for("reacher")
    fb = s.feedback("move a bit to the left")
    fresh = (messages.fill_parsed(pb.ParsedFeedback(), fb), messages.fill_reading(pb.FeedbackReading(), fb))
    for _ in range(2):  # built, then copied
        out = pb.AdjustResponse()
        messages.fill_feedback(out.feedback, out.reading, fb, None)
        assert (out.feedback, out.reading) == fresh
    other = replace(fb, text="another text")  # another Feedback: its own parts, never the first one's
    out = pb.AdjustResponse()
    messages.fill_feedback(out.feedback, out.reading, other, None)
    assert out.feedback.text == "another text" and out.reading.label_text == "another text"
    for k in range(messages.BUILT_LIMIT + 5):
        messages.fill_feedback(pb.ParsedFeedback(), pb.FeedbackReading(), replace(fb, text=f"t{k}"), None)
        assert len(messages.BUILT) <= messages.BUILT_LIMIT
    r = engine.adjust(s, example(), "move a bit to the left")
    assert messages.adjust_response(r, False).reading == fresh[1]
