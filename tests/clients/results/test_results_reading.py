"""How the client reports the reading of feedback text: what a domain reads, what a text parsed to, and how."""

from __future__ import annotations

from clients.results.reading import ParsedFeedback, feedback_of, reading_of, understanding_of
from nudge.v1 import nudge_pb2 as pb


def parsed() -> pb.ParsedFeedback:
    return pb.ParsedFeedback(text="reach higher", words=[pb.GroupWord(group="x", word="none"),
                                                         pb.GroupWord(group="y", word="up")])


def test_parsed_feedback():
    p = feedback_of(parsed())
    assert isinstance(p, ParsedFeedback)
    assert p.text == "reach higher" and p.words == (("x", "none"), ("y", "up"))
    assert p.as_dict() == {"x": "none", "y": "up"}


def test_reading_clause_by_clause():
    clause = pb.FeedbackClauseReading(text="a bit higher", phrase="higher", direction="up", size="small",
                                      reversed=False, negated=False, confidence=1.0, path=pb.READING_PATH_RULES)
    setattr(clause, "lambda", 0.5)
    encoded = pb.FeedbackClauseReading(text="scoot over", phrase="scoot over", direction="to the right",
                                       confidence=0.8, path=pb.READING_PATH_ENCODER)
    reading = pb.FeedbackReading(label_text="move up", size="small", size_words=["a bit"], confidence=0.8,
                                 path=pb.READING_PATH_ENCODER, clauses=[clause, encoded],
                                 notes=["'a bit' sets λ 0.5"])
    setattr(reading, "lambda", 0.5)
    r = reading_of(pb.AdjustResponse(reading=reading))
    assert (r.label_text, r.lam, r.size, r.size_words, r.confidence, r.path, r.notes) == \
        ("move up", 0.5, "small", ("a bit",), 0.8, "encoder", ("'a bit' sets λ 0.5",))
    first, second = r.clauses
    assert (first.text, first.phrase, first.direction, first.lam, first.size, first.reversed, first.negated,
            first.confidence, first.path) == ("a bit higher", "higher", "up", 0.5, "small", False, False, 1.0, "rules")
    assert second.path == "encoder" and second.lam == 0.0


def test_no_text_or_an_older_server_gives_no_reading():
    assert reading_of(pb.EncodeResponse()) is None


def test_a_path_this_client_does_not_know_is_unknown():
    r = reading_of(pb.AdjustResponse(reading=pb.FeedbackReading(path=pb.READING_PATH_UNSPECIFIED)))
    assert r.path == "unknown"


def test_understanding():
    size = pb.FeedbackSizeClass(name="small", words=["a bit", "slightly"])
    setattr(size, "lambda", 0.5)
    u = understanding_of(pb.DomainInfo(understanding=pb.FeedbackUnderstanding(
        encoder=True, encoder_version="text-1a2b3c4d5e6f", threshold=0.6, min_similarity=0.3, sizes=[size],
        reversing=["less"], needs_context=["the opposite way"], max_words=24, max_clauses=3, sized_moves=False)))
    assert (u.encoder, u.encoder_version, u.threshold, u.min_similarity) == (True, "text-1a2b3c4d5e6f", 0.6, 0.3)
    assert u.sizes == {"small": (0.5, ("a bit", "slightly"))}
    assert (u.reversing, u.needs_context, u.max_words, u.max_clauses, u.sized_moves) == \
        (("less",), ("the opposite way",), 24, 3, False)
    assert understanding_of(pb.DomainInfo()) is None
