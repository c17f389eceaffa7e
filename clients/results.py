"""What the client returns: small frozen dataclasses with numpy arrays, built from the wire messages here
and nowhere else, so no protobuf type reaches a caller.

Points on the plane are ``(x, y)`` tuples in the domain's plane units (reacher: metres, nav2d: arena
units); trajectories are float32 arrays of shape ``(length, state_dim)``. :func:`as_json` turns any result
into plain JSON values (arrays become nested lists) for scripts.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from clients.arrays import from_tensor
from nudge.layout import StateField
from nudge.v1 import nudge_pb2 as pb
from nudge.vocab import WordGroup

Point2 = tuple[float, float]


@dataclass(frozen=True, eq=False)
class DomainInfo:
    name: str
    # the name requests use, e.g. "reacher"
    description: str
    # one line for people
    trajectory_length: int
    # states per trajectory
    dt: float
    # seconds between states
    state_fields: tuple[StateField, ...]
    # the columns of a state, in order, with units and accepted ranges
    word_groups: tuple[WordGroup, ...]
    # the feedback vocabulary, one group per axis
    example_feedback: tuple[str, ...]
    # feedback texts the server reads
    model_version: str
    # content-derived id of the served export
    model_sha256: str
    # sha256 of the export's manifest.json
    embedding_dim: int
    # dimension of points and feedback vectors
    metrics: dict
    # validation metrics of the served model

    @property
    def state_shape(self) -> tuple[int, int]:
        return (self.trajectory_length, len(self.state_fields))


@dataclass(frozen=True, eq=False)
class Limits:
    max_lambdas: int
    # most lambda values one Extrapolate may ask for
    max_abs_lambda: float
    # largest |lambda| accepted
    max_message_bytes: int
    # largest request the server accepts


@dataclass(frozen=True, eq=False)
class Info:
    domains: tuple[DomainInfo, ...]
    # every served domain
    default_domain: str
    # the domain of a request that names none
    server_version: str
    # the server build
    limits: Limits
    # request limits

    def domain(self, name: str) -> DomainInfo:
        for d in self.domains:
            if d.name == name:
                return d
        raise KeyError(f"domain {name!r} is not served; served: {[d.name for d in self.domains]}")


@dataclass(frozen=True, eq=False)
class ParsedFeedback:
    text: str
    # the canonical text of the parsed label, e.g. "reach higher"
    words: tuple[tuple[str, str], ...]
    # (group, word) per group, e.g. (("x", "none"), ("y", "up"))

    def as_dict(self) -> dict[str, str]:
        return dict(self.words)


@dataclass(frozen=True, eq=False)
class VerificationResult:
    passed: bool
    # the server's verdict
    summary: str
    # one line for people, written by the server
    realized: np.ndarray
    # states actually reached, (length, state_dim)
    actions: np.ndarray | None
    # reacher: controls applied, (length - 1, 2) in [-1, 1]; None for nav2d
    tracking_rmse: float
    # reacher: rad between decoded and realized joint angles; nav2d: to the snapped path
    decoded_final: Point2 | None
    # final plane position of the decoded trajectory
    realized_final: Point2 | None
    # final plane position actually reached
    original_final: Point2 | None
    # final plane position of the trajectory sent
    realized_change: Point2 | None
    # realized_final - original_final
    requested_direction: Point2 | None
    # unit vector of the direction the feedback asks for, times sign(lambda); (0, 0) for "stay" or lambda 0
    angle_deg: float
    # angle between realized_change and requested_direction; 0.0 (unset on the wire) when no direction is asked
    angle_threshold_deg: float
    # the largest angle that passes
    direction_ok: bool
    # the change is the one asked for: within the angle threshold and long enough along the direction (the
    # server's summary says by how much), or for "stay" small enough to count as no change
    illegal_steps: tuple[int, ...]
    # nav2d: steps that are not a legal one-cell move
    off_grid_states: tuple[int, ...]
    # nav2d: states off the grid


@dataclass(frozen=True, eq=False)
class EncodeResult:
    domain: str
    # the domain that answered
    embedding: np.ndarray
    # the trajectory's point or the feedback's vector, (embedding_dim,)
    feedback: ParsedFeedback | None
    # what the feedback parsed to; None when a trajectory was encoded


@dataclass(frozen=True, eq=False)
class AdjustResult:
    domain: str
    # the domain that answered
    trajectory: np.ndarray
    # D_tau(E_tau(tau) + E_l(f)), (length, state_dim)
    feedback: ParsedFeedback
    # what the feedback parsed to
    point_before: np.ndarray
    # E_tau(tau), (embedding_dim,)
    point_after: np.ndarray
    # E_tau(tau) + E_l(f)
    verification: VerificationResult | None
    # None unless verification was asked for
    recording: str | None
    # path of the .rrd on the server; None unless recorded

    @property
    def words(self) -> tuple[tuple[str, str], ...]:
        return self.feedback.words

    @property
    def text(self) -> str:
        return self.feedback.text


@dataclass(frozen=True, eq=False)
class GroupDistribution:
    group: str
    # the word group
    words: tuple[str, ...]
    # its words, in bin order
    probabilities: np.ndarray
    # one probability per word, (len(words),)


@dataclass(frozen=True, eq=False)
class DescribeResult:
    domain: str
    # the domain that answered
    text: str
    # the most likely description, e.g. "move up and to the right"
    feedback: ParsedFeedback
    # the words chosen, one per group
    distributions: tuple[GroupDistribution, ...]
    # every group's distribution
    confidence: float
    # product over groups of the chosen word's probability
    point_before: np.ndarray
    # E_tau(before)
    point_after: np.ndarray
    # E_tau(after)
    recording: str | None
    # path of the .rrd on the server; None unless recorded


@dataclass(frozen=True, eq=False)
class ExtrapolationStep:
    lam: float
    # the lambda of this step
    trajectory: np.ndarray
    # D_tau(E_tau(tau) + lam * E_l(f)), (length, state_dim)
    point: np.ndarray
    # E_tau(tau) + lam * E_l(f)
    final_position: Point2 | None
    # final plane position of the decoded trajectory
    verification: VerificationResult | None
    # None unless verification was asked for


@dataclass(frozen=True, eq=False)
class ExtrapolateResult:
    domain: str
    # the domain that answered
    feedback: ParsedFeedback
    # what the feedback parsed to
    steps: tuple[ExtrapolationStep, ...]
    # one per lambda, in request order
    recording: str | None
    # path of the .rrd on the server; None unless recorded

    @property
    def lambdas(self) -> tuple[float, ...]:
        return tuple(s.lam for s in self.steps)


# ---- wire -> results -------------------------------------------------------------------------------------

def _point2(msg, field: str) -> Point2 | None:
    if not msg.HasField(field):
        return None
    p = getattr(msg, field)
    return (p.x, p.y)


def _tensor(msg, field: str) -> np.ndarray | None:
    return from_tensor(getattr(msg, field)) if msg.HasField(field) else None


def info_of(r: pb.InfoResponse) -> Info:
    domains = tuple(
        DomainInfo(
            name=d.name, description=d.description, trajectory_length=d.trajectory_length, dt=d.dt,
            state_fields=tuple(StateField(f.name, f.unit, f.description, f.low, f.high) for f in d.state_fields),
            word_groups=tuple(WordGroup(g.name, tuple(g.words)) for g in d.word_groups),
            example_feedback=tuple(d.example_feedback), model_version=d.model_version,
            model_sha256=d.model_sha256, embedding_dim=d.embedding_dim, metrics=dict(d.metrics),
        )
        for d in r.domains
    )
    limits = Limits(r.limits.max_lambdas, r.limits.max_abs_lambda, r.limits.max_message_bytes)
    return Info(domains, r.default_domain, r.server_version, limits)


def feedback_of(p: pb.ParsedFeedback) -> ParsedFeedback:
    return ParsedFeedback(p.text, tuple((w.group, w.word) for w in p.words))


def verification_of(v: pb.Verification) -> VerificationResult:
    return VerificationResult(
        passed=v.passed, summary=v.summary, realized=_tensor(v, "realized"), actions=_tensor(v, "actions"),
        tracking_rmse=v.tracking_rmse, decoded_final=_point2(v, "decoded_final"),
        realized_final=_point2(v, "realized_final"), original_final=_point2(v, "original_final"),
        realized_change=_point2(v, "realized_change"), requested_direction=_point2(v, "requested_direction"),
        angle_deg=v.angle_deg, angle_threshold_deg=v.angle_threshold_deg, direction_ok=v.direction_ok,
        illegal_steps=tuple(v.illegal_steps), off_grid_states=tuple(v.off_grid_states),
    )


def _verification(msg) -> VerificationResult | None:
    return verification_of(msg.verification) if msg.HasField("verification") else None


def encode_of(r: pb.EncodeResponse) -> EncodeResult:
    return EncodeResult(r.domain, from_tensor(r.embedding), feedback_of(r.feedback) if r.HasField("feedback") else None)


def adjust_of(r: pb.AdjustResponse) -> AdjustResult:
    return AdjustResult(
        domain=r.domain, trajectory=from_tensor(r.trajectory), feedback=feedback_of(r.feedback),
        point_before=from_tensor(r.point_before), point_after=from_tensor(r.point_after),
        verification=_verification(r), recording=r.recording or None,
    )


def describe_of(r: pb.DescribeResponse) -> DescribeResult:
    return DescribeResult(
        domain=r.domain, text=r.text, feedback=feedback_of(r.feedback),
        distributions=tuple(GroupDistribution(d.group, tuple(d.words), np.asarray(d.probabilities, np.float32))
                            for d in r.distributions),
        confidence=r.confidence, point_before=from_tensor(r.point_before), point_after=from_tensor(r.point_after),
        recording=r.recording or None,
    )


def extrapolate_of(r: pb.ExtrapolateResponse) -> ExtrapolateResult:
    steps = tuple(
        # "lambda" is a Python keyword, so the field is read by name
        ExtrapolationStep(lam=getattr(s, "lambda"), trajectory=from_tensor(s.trajectory),
                          point=from_tensor(s.point), final_position=_point2(s, "final_position"),
                          verification=_verification(s))
        for s in r.steps
    )
    return ExtrapolateResult(r.domain, feedback_of(r.feedback), steps, r.recording or None)


# ---- results -> JSON -------------------------------------------------------------------------------------

def as_json(value):
    """Any result (or nesting of them) -> JSON-ready values: arrays become nested lists of floats."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: as_json(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {str(k): as_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [as_json(v) for v in value]
    return value
