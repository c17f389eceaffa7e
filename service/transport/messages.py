"""Engine results <-> ``nudge.v1`` messages: the transport's converters (tensors go through :mod:`nudge.wire`).

Answers use the encoding of the request: ``values`` when the request's tensors travelled as `values`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from nudge import wire
from nudge.conversation import KINDS
from nudge.errors import InvalidInput
from nudge.v1 import nudge_pb2 as pb

if TYPE_CHECKING:
    from nudge.familiarity import Familiarity
    from service.engine import Adjusted, Described, Extrapolated, Feedback, Served
    from service.verify import Verification


def decoding_of(value: int) -> str:
    """A request's Decoding -> the engine's name (UNSPECIFIED: anchored, the default); an enum value this
    build does not know is the caller's error."""
    if value == pb.DECODING_UNSPECIFIED:
        return "anchored"
    try:
        return wire.DECODING_NAMES[value]
    except KeyError:
        raise InvalidInput(f"decoding {value} is not a known Decoding; expected DECODING_ANCHORED (1) or "
                           f"DECODING_PLAIN (2)") from None


def fill_familiarity(out: pb.Familiarity, f: Familiarity) -> pb.Familiarity:
    out.reconstruction_error, out.reconstruction_percentile = f.reconstruction_error, f.reconstruction_percentile
    out.nearest_distance, out.nearest_percentile, out.familiar = f.nearest_distance, f.nearest_percentile, f.familiar
    out.consistency_error, out.consistency_percentile = f.consistency_error, f.consistency_percentile
    if f.error_kind:
        out.error_probability, out.error_flagged, out.error_kind = f.error_probability, f.error_flagged, f.error_kind
    return out


def fill_parsed(out: pb.ParsedFeedback, fb: Feedback) -> pb.ParsedFeedback:
    """engine.Feedback -> the (empty) ParsedFeedback ``out``, in place."""
    out.text = fb.text
    for group, word in fb.words:
        out.words.add(group=group, word=word)
    return out


PATHS = {"grammar": pb.READING_PATH_GRAMMAR, "rules": pb.READING_PATH_RULES, "encoder": pb.READING_PATH_ENCODER,
         "ask": pb.READING_PATH_ASK, "conversation": pb.READING_PATH_CONVERSATION}
"""The reader's path names -> the proto's ReadingPath."""


def fill_reading(out: pb.FeedbackReading, fb: Feedback) -> pb.FeedbackReading:
    """How a text was read (nudge.text.reader.Reading) -> the (empty) FeedbackReading ``out``, in place."""
    from nudge.text.rules import direction_name

    r = fb.reading
    out.label_text, out.confidence = fb.text, float(r.confidence)
    setattr(out, "lambda", float(fb.lam))  # `lambda` is a Python keyword
    out.size, out.path = r.size, PATHS[r.path]
    out.size_words.extend(r.size_words)
    out.notes.extend(r.notes)
    out.exact = bool(r.exact)
    if fb.ask is not None:
        fill_ask(out.ask, fb.ask)
    for group, word in fb.words:
        out.words.add(group=group, word=word)
    for c in r.clauses:
        cl = out.clauses.add(text=c.clause.text, phrase=c.clause.phrase, size=c.clause.size,
                             reversed=c.clause.reversed, negated=c.clause.negated, confidence=float(c.confidence),
                             path=PATHS[c.path], direction="" if c.clause.negated else direction_name(c.direction))
        setattr(cl, "lambda", float(c.lam))
    return out


def ask_of(msg: pb.Ask, s: Served):
    """A request's Ask -> nudge.asks.Ask, validated against the domain (finite, in range, whole cells)."""
    from nudge.asks import checked

    d = s.domain
    return checked(msg.dx, msg.dy, msg.sized, msg.steps if msg.steps else 1.0, whole=d.sized_moves,
                   unit=d.display_unit)


def fill_ask(out: pb.Ask, ask) -> pb.Ask:
    out.dx, out.dy, out.sized, out.steps = float(ask.dx) + 0.0, float(ask.dy) + 0.0, bool(ask.sized), float(ask.steps)
    return out


def fill_realization(out: pb.Realization, r, s: Served) -> pb.Realization:
    """nudge.realization.Realization -> the (empty) wire message ``out``; points in display units."""
    d = s.domain
    out.met, out.iterations, out.seconds = bool(r.met), int(r.iterations), float(r.seconds)
    out.limit, out.summary = r.limit, r.summary
    out.corrected, out.first_verification, out.reprojected = bool(r.corrected), r.first, bool(r.reprojected)
    for label, lam in r.parts:
        out.parts.add(label_text=d.render(label), **{"lambda": float(lam)})
    for name in ("asked", "realized", "closest"):
        xy = getattr(r, name) * d.display_scale
        point = getattr(out, name)
        point.x, point.y = float(xy[0]) + 0.0, float(xy[1]) + 0.0
    return out


TURN_KINDS = {kind: pb.TurnKind.Value(f"TURN_KIND_{kind.upper()}") for kind in KINDS}
"""nudge.conversation.KINDS -> the proto's TurnKind (a kind the proto lacks fails at import)."""
KIND_NAMES = {v: k for k, v in TURN_KINDS.items()}


def conversation_of(msg: pb.Conversation, s: Served, trajectory, limits):
    """A request's Conversation -> nudge.conversation.Conversation, checked against the request (bounds first,
    from the encoded size, before any tensor is decoded)."""
    from nudge.asks import Ask
    from nudge.conversation import Conversation, Turn, check, check_bounds

    d = s.domain
    shape = d.layout.shape
    check_bounds(len(msg.turns), msg.ByteSize(), max_turns=limits.max_turns, max_bytes=limits.max_conversation_bytes)
    start = wire.to_array(msg.start, "conversation.start", shape) if msg.HasField("start") else trajectory
    turns = []
    for k, t in enumerate(msg.turns, 1):
        if t.kind not in KIND_NAMES:
            raise InvalidInput(f"conversation turn {k} has kind {t.kind}; expected a TurnKind (send the turn as "
                               "its answer returned it)")
        if not t.HasField("executed"):
            raise InvalidInput(f"conversation turn {k} has no executed behaviour; send the turn as its answer "
                               "returned it")
        executed = wire.to_array(t.executed, f"conversation.turns[{k - 1}].executed", shape)
        turns.append(Turn(t.domain, t.feedback, Ask(t.ask.dx, t.ask.dy, t.ask.sized, t.ask.steps or 1.0),
                          Ask(t.intended_total.dx, t.intended_total.dy, t.intended_total.sized),
                          executed, KIND_NAMES[t.kind], t.read_as, tuple(t.refers_to),
                          Ask(t.total.dx, t.total.dy, True), t.passed if t.verified else None, t.started_from))
    conv = Conversation(start, tuple(turns))
    check(conv, domain=d.name, shape=shape, trajectory=trajectory)
    for k, t in enumerate(turns, 1):
        s.trajectory(t.executed, f"conversation turn {k}'s executed behaviour")
    s.trajectory(start, "conversation.start")
    return conv


def fill_turn(out: pb.Turn, t, values: bool) -> pb.Turn:
    """nudge.conversation.Turn -> the (empty) wire message ``out``, in place."""
    out.domain, out.feedback, out.read_as, out.kind = t.domain, t.feedback, t.read_as, TURN_KINDS[t.kind]
    fill_ask(out.ask, t.ask)
    fill_ask(out.intended_total, t.intended)
    if t.total is not None:
        fill_ask(out.total, t.total)
    wire.fill(out.executed, t.executed, values)
    out.refers_to.extend(t.refers_to)
    out.verified, out.passed, out.started_from = t.passed is not None, bool(t.passed), int(t.started_from)
    return out


Memo = dict
"""One batched answer's already-built parts: the feedback parts by the id of their Feedback (a batch with one
text for every item builds its ParsedFeedback and FeedbackReading once and copies them (C) into each item, not
once per item in Python: 64 answers 553 -> 277 µs, ``tools/profile_stages.py`` before and after), and an
Adjust item's shared fields (:func:`adjust_template`)."""


BUILT_LIMIT = 256
"""Feedbacks whose wire parts :data:`BUILT` keeps: a server's repeated texts are few, and a structured ask
or a conversation turn makes a new Feedback per call, so a full table (~0.5 MB) is emptied."""
BUILT: dict[int, tuple] = {}
"""Single answers' already-built feedback parts, by the id of their Feedback, each entry holding the Feedback
itself (so its id names no other object while the entry lives): a repeated text's Feedback comes from the
engine's parse cache, and its ParsedFeedback and FeedbackReading are copied (C) instead of built field by
field in Python on every call. Emptied when full; plain dict reads and writes, safe from any thread."""


def fill_feedback(parsed: pb.ParsedFeedback, reading: pb.FeedbackReading, fb: Feedback, memo: Memo | None) -> None:
    """``fb`` -> the (empty) ``parsed`` and ``reading``, in place; built once per Feedback of ``memo`` (a
    batch's), or of :data:`BUILT` (single answers)."""
    if memo is None:
        kept = BUILT.get(id(fb))
        if kept is None or kept[0] is not fb:
            if len(BUILT) >= BUILT_LIMIT:
                BUILT.clear()
            kept = BUILT[id(fb)] = (fb, fill_parsed(pb.ParsedFeedback(), fb), fill_reading(pb.FeedbackReading(), fb))
        parsed.CopyFrom(kept[1])
        reading.CopyFrom(kept[2])
        return
    built = memo.get(id(fb))  # the batch's results hold every fb for as long as the memo lives
    if built is None:
        built = memo[id(fb)] = (fill_parsed(pb.ParsedFeedback(), fb), fill_reading(pb.FeedbackReading(), fb))
    parsed.CopyFrom(built[0])
    reading.CopyFrom(built[1])


def fill_verification(out: pb.Verification, v: Verification, values: bool = False) -> pb.Verification:
    """service.verify.Verification -> the (empty) wire message ``out``, in place; fields the check does not
    produce stay unset."""
    out.passed, out.summary, out.direction_ok = bool(v.passed), v.summary, bool(v.direction_ok)
    out.executed_by = wire.EXECUTORS[v.executed_by]
    wire.fill(out.realized, v.realized, values)
    if v.actions is not None:
        wire.fill(out.actions, v.actions, values)
    for name in ("tracking_rmse", "angle_deg", "angle_threshold_deg"):
        if getattr(v, name) is not None:
            setattr(out, name, float(getattr(v, name)))
    out.saturated, out.limit = bool(v.saturated), v.limit
    if v.asked_change is not None:
        out.sized, out.size_ok = True, bool(v.size_ok)
        out.length_tolerance, out.direction_tolerance_deg = float(v.length_tolerance), float(v.direction_tolerance_deg)
    for name in ("decoded_final", "realized_final", "original_final", "realized_change", "requested_direction",
                 "asked_change"):
        xy = getattr(v, name)
        if xy is not None:
            point = getattr(out, name)
            point.x, point.y = float(xy[0]), float(xy[1])
    return out


def adjust_template(r: Adjusted, memo: Memo) -> pb.AdjustResponse:
    """What a batch's Adjust items with ``r``'s feedback, decoding and shapes share, built once per batch and
    copied (C) into each: the domain, the decoding, the feedback parts and the tensors' shapes and dtype."""
    key = ("adjust", id(r.feedback), r.domain, r.decoding, r.trajectory.shape, r.point_before.shape,
           r.point_after.shape)
    t = memo.get(key)
    if t is None:
        t = memo[key] = pb.AdjustResponse(domain=r.domain, decoding=wire.DECODINGS[r.decoding])
        fill_feedback(t.feedback, t.reading, r.feedback, memo)
        for tensor, a in ((t.trajectory, r.trajectory), (t.point_before, r.point_before),
                          (t.point_after, r.point_after)):
            wire.fill_header(tensor, a.shape)
    return t


def adjust_response(r: Adjusted, values: bool, out: pb.AdjustResponse | None = None, memo: Memo | None = None,
                    s: Served | None = None) -> pb.AdjustResponse:
    """``out``: an empty message to fill in place (a batch's item), else a new one; ``memo``: a batch's (its
    items start from :func:`adjust_template`: the same message, with fewer field writes per item); ``s``: the served
    domain (needed for a realization's display units)."""
    out = pb.AdjustResponse() if out is None else out
    if memo is not None:
        out.CopyFrom(adjust_template(r, memo))
        out.recording = r.recording
        for tensor, a in ((out.trajectory, r.trajectory), (out.point_before, r.point_before),
                          (out.point_after, r.point_after)):
            wire.fill_data(tensor, a, values)
    else:
        out.domain, out.recording, out.decoding = r.domain, r.recording, wire.DECODINGS[r.decoding]
        wire.fill(out.trajectory, r.trajectory, values)
        fill_feedback(out.feedback, out.reading, r.feedback, None)
        wire.fill(out.point_before, r.point_before, values)
        wire.fill(out.point_after, r.point_after, values)
    if r.realization is not None and s is not None:
        fill_realization(out.realization, r.realization, s)
    fill_familiarity(out.familiarity, r.familiarity)
    if r.verification is not None:
        fill_verification(out.verification, r.verification, values)
    if r.turn is not None:
        fill_turn(out.turn, r.turn, values)
    return out


def describe_response(s: Served, r: Described, values: bool) -> pb.DescribeResponse:
    out = pb.DescribeResponse(
        domain=r.domain, text=r.feedback.text, confidence=r.confidence, recording=r.recording,
        distributions=[pb.GroupDistribution(group=g.name, words=g.words, probabilities=r.distributions[g.name].tolist())
                       for g in s.domain.vocab.groups])
    fill_parsed(out.feedback, r.feedback)
    wire.fill(out.point_before, r.point_before, values)
    wire.fill(out.point_after, r.point_after, values)
    fill_familiarity(out.familiarity_before, r.familiarity_before)
    fill_familiarity(out.familiarity_after, r.familiarity_after)
    if r.change is not None:
        fill_ask(out.change, r.change)
    out.sized_text = r.sized_text
    return out


def extrapolate_response(r: Extrapolated, values: bool, out: pb.ExtrapolateResponse | None = None,
                         memo: Memo | None = None) -> pb.ExtrapolateResponse:
    """``out``: an empty message to fill in place (a batch's item), else a new one; ``memo``: a batch's."""
    out = pb.ExtrapolateResponse() if out is None else out
    out.domain, out.recording, out.decoding = r.domain, r.recording, wire.DECODINGS[r.decoding]
    fill_feedback(out.feedback, out.reading, r.feedback, memo)
    fill_familiarity(out.familiarity, r.familiarity)
    for k, lam in enumerate(r.lambdas):
        step = out.steps.add()
        setattr(step, "lambda", float(lam))  # `lambda` is a Python keyword
        wire.fill(step.trajectory, r.trajectories[k], values)
        wire.fill(step.point, r.points[k], values)
        step.final_position.x, step.final_position.y = (float(c) for c in r.final_positions[k])
        if r.verifications:
            fill_verification(step.verification, r.verifications[k], values)
    return out


def batch(out, results, convert, values: bool, **kw):
    """A batched answer: ``out`` (the response, its domain set) with one item per result, each filled by
    ``convert(result, values, item, memo, **kw)`` in place, as a single call's answer would be (building each
    item and appending it would copy it once more); ``memo`` (:data:`Memo`) is shared by the batch's items."""
    memo: Memo = {}
    for r in results:
        convert(r, values, out.items.add(), memo, **kw)
    return out
