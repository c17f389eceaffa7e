"""Encode's answer: a trajectory's point (with its familiarity) or a feedback text's vector (with what it
parsed to and how it was read).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from clients.arrays import from_tensor
from clients.results.input import InputReport, input_report_in
from clients.results.familiarity import Familiarity, familiarity_of
from clients.results.reading import FeedbackReading, ParsedFeedback, feedback_of, reading_of
from nudge.v1 import nudge_pb2 as pb


@dataclass(frozen=True, eq=False)
class EncodeResult:
    # the domain that answered
    domain: str
    # the trajectory's point or the feedback's vector, (embedding_dim,)
    embedding: np.ndarray
    # what the feedback parsed to; None when a trajectory was encoded
    feedback: ParsedFeedback | None
    # how familiar the trajectory is to the model; None when feedback was encoded
    familiarity: Familiarity | None = None
    # how the feedback text was read; None when no text was sent (or an older server)
    reading: FeedbackReading | None = None
    # what was done to a trajectory sent in the caller's own layout (dt=, unit=); None otherwise
    input_report: InputReport | None = None


def encode_of(r: pb.EncodeResponse) -> EncodeResult:
    return EncodeResult(r.domain, from_tensor(r.embedding), feedback_of(r.feedback) if r.HasField("feedback") else None,
                        familiarity_of(r, "familiarity"), reading=reading_of(r),
                        input_report=input_report_in(r))
