"""Describe's answer: the feedback that best names the change from one trajectory to another, with every
word group's distribution behind it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from clients.arrays import from_tensor
from clients.results.ask import Ask, ask_in
from clients.results.convert import recording
from clients.results.input import InputReport, input_report_in
from clients.results.familiarity import Familiarity, familiarity_of
from clients.results.reading import ParsedFeedback, feedback_of
from nudge.v1 import nudge_pb2 as pb


@dataclass(frozen=True, eq=False)
class GroupDistribution:
    # the word group
    group: str
    # its words, in bin order
    words: tuple[str, ...]
    # one probability per word, (len(words),)
    probabilities: np.ndarray


@dataclass(frozen=True, eq=False)
class DescribeResult:
    # the domain that answered
    domain: str
    # the most likely description, e.g. "move up and to the right"
    text: str
    # the words chosen, one per group
    feedback: ParsedFeedback
    # every group's distribution
    distributions: tuple[GroupDistribution, ...]
    # product over groups of the chosen word's probability
    confidence: float
    # E_tau(before)
    point_before: np.ndarray
    # E_tau(after)
    point_after: np.ndarray
    # path of the .rrd on the server; None unless recorded
    recording: str | None
    # how familiar each trajectory is to the model; None from a server that does not say
    familiarity_before: Familiarity | None = None
    familiarity_after: Familiarity | None = None
    # the measured change of the final position in display units: a sized ask that adjust(ask=...) takes
    # back; None from an older server
    change: Ask | None = None
    # it in words with its size, "reach higher by about 4.8 cm" (nav2d exact cells); "" from an older server
    sized_text: str = ""
    # what was done to the pair sent in the caller's own layout (dt=, unit=); None otherwise
    input_report: InputReport | None = None


def describe_of(r: pb.DescribeResponse) -> DescribeResult:
    return DescribeResult(
        domain=r.domain, text=r.text, feedback=feedback_of(r.feedback),
        distributions=tuple(GroupDistribution(d.group, tuple(d.words), np.asarray(d.probabilities, np.float32))
                            for d in r.distributions),
        confidence=r.confidence, point_before=from_tensor(r.point_before), point_after=from_tensor(r.point_after),
        recording=recording(r), familiarity_before=familiarity_of(r, "familiarity_before"),
        familiarity_after=familiarity_of(r, "familiarity_after"), change=ask_in(r, "change"),
        sized_text=r.sized_text, input_report=input_report_in(r),
    )
