"""Adjust's answer: the trajectory decoded from the point moved by the feedback, the points before and
after, and what the server checked and recorded.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from clients.arrays import from_tensor
from clients.results.ask import Realization, realization_in
from clients.results.convert import decoding, recording
from clients.results.input import InputReport, input_report_in
from clients.results.familiarity import Familiarity, familiarity_of
from clients.results.reading import FeedbackReading, ParsedFeedback, feedback_of, reading_of
from clients.results.turn import TurnResult, turn_in
from clients.results.verification import VerificationResult, verification_in
from nudge.v1 import nudge_pb2 as pb


@dataclass(frozen=True, eq=False)
class AdjustResult:
    # the domain that answered
    domain: str
    # the adjusted behaviour, (length, state_dim): anchored at tau's first state unless decoding is "plain"
    trajectory: np.ndarray
    # what the feedback parsed to
    feedback: ParsedFeedback
    # E_tau(tau), (embedding_dim,)
    point_before: np.ndarray
    # E_tau(tau) + E_l(f)
    point_after: np.ndarray
    # None unless verification was asked for
    verification: VerificationResult | None
    # path of the .rrd on the server; None unless recorded
    recording: str | None
    # how familiar tau is to the model; None from a server that does not say
    familiarity: Familiarity | None = None
    # "anchored" or "plain"
    decoding: str = "plain"
    # how the feedback was read (its ``ask``: what was executed); None from an older server
    reading: FeedbackReading | None = None
    # how a sized ask was met in execution; None for an unsized one (or an older server)
    realization: Realization | None = None
    # a conversation's turn (clients.session keeps them); None outside a conversation
    turn: TurnResult | None = None
    # what was done to a trajectory sent in the caller's own layout (dt=, unit=): the answer is in the
    # model's; None otherwise
    input_report: InputReport | None = None

    @property
    def words(self) -> tuple[tuple[str, str], ...]:
        return self.feedback.words

    @property
    def text(self) -> str:
        return self.feedback.text


def adjust_of(r: pb.AdjustResponse) -> AdjustResult:
    return AdjustResult(
        domain=r.domain, trajectory=from_tensor(r.trajectory), feedback=feedback_of(r.feedback),
        point_before=from_tensor(r.point_before), point_after=from_tensor(r.point_after),
        verification=verification_in(r), recording=recording(r),
        familiarity=familiarity_of(r, "familiarity"), decoding=decoding(r), reading=reading_of(r),
        realization=realization_in(r), turn=turn_in(r), input_report=input_report_in(r),
    )
