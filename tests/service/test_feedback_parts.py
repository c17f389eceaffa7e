"""A single answer's feedback parts come from a bounded table of already-built messages: the same fields as
built anew, for the Feedback they were built from only, and the table never grows past its limit. A batch's
items start from parts built once per batch: each is the single answer field for field."""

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


def test_a_batchs_items_are_the_single_answers_field_for_field(artifacts):
    """Items start from a template per feedback (shared fields built once): each item is exactly the answer the
    same result gets alone, in either tensor encoding, with two feedbacks mixed, a verification and a
    recording name on some items, and tensors of another dtype than float32."""
    import numpy as np

    from service.verify import verify

    engine = Engine(models.load_all(artifacts), verify=verify)
    s = engine.served_for("reacher")
    x = example()
    rs = engine.adjust_batch(s, np.stack([x, x[::-1].copy(), x]), ["reach higher", "move a bit to the left",
                                                                    "reach higher"])
    rs[1].recording = "adjust-0001.rrd"
    rs[2].point_after = rs[2].point_after.astype(np.float64)
    rs[2].verification = engine.adjust(s, x, "reach higher", verify=True).verification
    for values in (False, True):
        out = messages.batch(pb.AdjustResponse(domain="reacher"), rs, messages.adjust_response, values, s=s)
        assert len(out.items) == 3
        for item, r in zip(out.items, rs):
            alone = messages.adjust_response(r, values, s=s)
            assert item == alone
            assert item.SerializeToString(deterministic=True) == alone.SerializeToString(deterministic=True)
        assert out.items[0].feedback.text != out.items[1].feedback.text == rs[1].feedback.text
        assert len(out.items[2].point_after.data if not values else out.items[2].point_after.values) > 0
