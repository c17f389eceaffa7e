"""Extrapolate's answer: one decoded trajectory per λ along the feedback's vector, each optionally verified."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from clients.arrays import from_tensor
from clients.results.convert import Point2, decoding, point2, recording
from clients.results.input import InputReport, input_report_in
from clients.results.familiarity import Familiarity, familiarity_of
from clients.results.reading import FeedbackReading, ParsedFeedback, feedback_of, reading_of
from clients.results.verification import VerificationResult, verification_in
from nudge.v1 import nudge_pb2 as pb


@dataclass(frozen=True, eq=False)
class ExtrapolationStep:
    # the lambda of this step
    lam: float
    # D_tau(E_tau(tau) + lam * E_l(f)), (length, state_dim)
    trajectory: np.ndarray
    # E_tau(tau) + lam * E_l(f)
    point: np.ndarray
    # final plane position of the decoded trajectory
    final_position: Point2 | None
    # None unless verification was asked for
    verification: VerificationResult | None


@dataclass(frozen=True, eq=False)
class ExtrapolateResult:
    # the domain that answered
    domain: str
    # what the feedback parsed to
    feedback: ParsedFeedback
    # one per lambda, in request order
    steps: tuple[ExtrapolationStep, ...]
    # path of the .rrd on the server; None unless recorded
    recording: str | None
    # how familiar tau is to the model; None from a server that does not say
    familiarity: Familiarity | None = None
    # "anchored" or "plain"
    decoding: str = "plain"
    # how the feedback text was read; None when no text was sent (or an older server)
    reading: FeedbackReading | None = None
    # what was done to a trajectory sent in the caller's own layout (dt=, unit=); None otherwise
    input_report: InputReport | None = None

    @property
    def lambdas(self) -> tuple[float, ...]:
        return tuple(s.lam for s in self.steps)


def extrapolate_of(r: pb.ExtrapolateResponse) -> ExtrapolateResult:
    steps = tuple(
        # "lambda" is a Python keyword, so the field is read by name
        ExtrapolationStep(lam=getattr(s, "lambda"), trajectory=from_tensor(s.trajectory),
                          point=from_tensor(s.point), final_position=point2(s, "final_position"),
                          verification=verification_in(s))
        for s in r.steps
    )
    return ExtrapolateResult(r.domain, feedback_of(r.feedback), steps, recording(r),
                             familiarity_of(r, "familiarity"), decoding(r), reading=reading_of(r),
                             input_report=input_report_in(r))
