"""The structured ask: a change of where the plane point ends (reacher: the fingertip, nav2d: the agent) in
the domain's display unit (``DomainInfo.display_unit``: reacher cm, nav2d whole cells), x right, y up.

Every feedback text is read into one (``FeedbackReading.ask``: what will be executed), Describe measures one
(``DescribeResult.change``, which Adjust accepts back), and Adjust and Extrapolate take one instead of text
(``NudgeClient.adjust(tau, ask=(2, 0))``). A sized ask's answer says how it was met in execution
(:class:`Realization`); Info states each direction's one-step size (:class:`StepSize`).

Unlike the rest of the results, every distance here is in display units, not plane units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from clients.results.convert import Point2, point2
from nudge.v1 import nudge_pb2 as pb


@dataclass(frozen=True)
class Ask:
    """A change in display units: sized (the change to realize, met within tolerance; nav2d exact cells) or
    unsized (only the direction of ``(dx, dy)`` counts, at ``steps`` feedback steps)."""

    # change along x (right +) and y (up +), in the domain's display unit
    dx: float
    dy: float
    # True: (dx, dy) is the change to realize; False: a direction at `steps` one-step sizes
    sized: bool
    # feedback steps (λ; "a bit" 0.5) of an unsized ask; ignored when sized
    steps: float = 1.0

    @classmethod
    def change(cls, dx: float, dy: float) -> "Ask":
        """The sized ask for exactly this change: ``Ask.change(-2, 0)`` is "2 cm left" on the reacher."""
        return cls(float(dx), float(dy), sized=True)

    @classmethod
    def direction(cls, dx: float, dy: float, steps: float = 1.0) -> "Ask":
        """The unsized ask for the direction of ``(dx, dy)`` at ``steps`` one-step sizes."""
        return cls(float(dx), float(dy), sized=False, steps=float(steps))

    @property
    def length(self) -> float:
        """|(dx, dy)| in display units (for an answer's unsized ask: the nominal step times ``steps``)."""
        return math.hypot(self.dx, self.dy)


@dataclass(frozen=True)
class LabelLambda:
    # the feedback label's canonical text, e.g. "move left"
    label_text: str
    # λ along that label's feedback vector
    lam: float


@dataclass(frozen=True)
class Realization:
    """How a sized ask was met in execution (the feedback offset searched with verification in the loop), or
    how a verified unsized ask was corrected there after its first decoding failed (``corrected``)."""

    # the realized change is within tolerance of the ask, and the workspace allows it from this start
    met: bool
    # loop iterations (each one decoder call and one batched execution) and the loop's seconds
    iterations: int
    seconds: float
    # the offset found: λ along each feedback label's vector
    parts: tuple[LabelLambda, ...]
    # in display units: the change asked, the change realized, the most of the ask this start allows
    asked: Point2 | None
    realized: Point2 | None
    closest: Point2 | None
    # "" when the workspace allows the ask; else why not ("beyond the reach: at most 3.1 cm right ...")
    limit: str
    # one line for people, written by the server
    summary: str
    # an unsized ask corrected in execution after its first decoding failed verification (``asked``: its
    # nominal step; ``met``: the correction passes); False for a sized ask
    corrected: bool = False
    # the first decoding's verification summary, when corrected
    first_verification: str = ""
    # the search from the behaviour's own point failed and the answer was found from the point of its
    # reconstruction, E_tau(D_tau(z)) (``parts`` then sum to point_after minus that point)
    reprojected: bool = False


@dataclass(frozen=True)
class StepSize:
    """One feedback direction's unsized step, in display units."""

    # the direction's label, e.g. "reach higher"
    label_text: str
    # the data's step
    nominal: float
    # the size the decoder makes it (median over training behaviours)
    decoded_median: float


# ---- wire -> results -------------------------------------------------------------------------------------

def ask_of(a: pb.Ask) -> Ask:
    return Ask(a.dx, a.dy, a.sized, a.steps)


def ask_in(msg, field: str) -> Ask | None:
    """``msg``'s Ask field ``field``; None when unset (an older server, or nothing to say)."""
    return ask_of(getattr(msg, field)) if msg.HasField(field) else None


def realization_of(r: pb.Realization) -> Realization:
    return Realization(
        met=r.met, iterations=r.iterations, seconds=r.seconds,
        parts=tuple(LabelLambda(p.label_text, getattr(p, "lambda")) for p in r.parts),
        asked=point2(r, "asked"), realized=point2(r, "realized"), closest=point2(r, "closest"),
        limit=r.limit, summary=r.summary, corrected=r.corrected, first_verification=r.first_verification,
        reprojected=r.reprojected,
    )


def realization_in(msg) -> Realization | None:
    """``msg``'s ``realization`` field; None for an unsized ask not corrected, or an older server."""
    return realization_of(msg.realization) if msg.HasField("realization") else None


def step_size_of(s: pb.StepSize) -> StepSize:
    return StepSize(s.label_text, s.nominal, s.decoded_median)
