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
from nudge.familiarity import Familiarity
from nudge.layout import StateField
from nudge.v1 import nudge_pb2 as pb
from nudge.wire import DECODING_NAMES  # a server that does not say (UNSPECIFIED) decoded plainly
from nudge.vocab import WordGroup

Point2 = tuple[float, float]


@dataclass(frozen=True, eq=False)
class DomainInfo:
    # the name requests use, e.g. "reacher"
    name: str
    # one line for people
    description: str
    # states per trajectory
    trajectory_length: int
    # seconds between states
    dt: float
    # the columns of a state, in order, with units and accepted ranges
    state_fields: tuple[StateField, ...]
    # the feedback vocabulary, one group per axis
    word_groups: tuple[WordGroup, ...]
    # feedback texts the server reads
    example_feedback: tuple[str, ...]
    # content-derived id of the served export
    model_version: str
    # sha256 of the export's manifest.json
    model_sha256: str
    # dimension of points and feedback vectors
    embedding_dim: int
    # validation metrics of the served model
    metrics: dict
    # how its responses flag unfamiliar input; None from a server that does not say
    familiarity: FamiliarityCalibration | None
    # what free text it reads beyond the word groups; None from a server that does not say
    understanding: "Understanding | None" = None

    @property
    def state_shape(self) -> tuple[int, int]:
        return (self.trajectory_length, len(self.state_fields))


@dataclass(frozen=True, eq=False)
class Understanding:
    """What free text a server reads for a domain (its FeedbackUnderstanding)."""

    # False: only the grammar's words are read (no sentence encoder)
    encoder: bool
    # the encoder's export id, e.g. "text-1a2b3c4d5e6f" ("" without one)
    encoder_version: str
    # below these a direction phrase is refused with the nearest readings
    threshold: float
    min_similarity: float
    # size class -> (λ, its words)
    sizes: dict
    # words that reverse a clause, and phrases refused because they need an earlier feedback
    reversing: tuple[str, ...]
    needs_context: tuple[str, ...]
    max_words: int
    max_clauses: int
    # moves carry a number of cells (nav2d) rather than a step scaled by λ
    sized_moves: bool


@dataclass(frozen=True, eq=False)
class FamiliarityCalibration:
    # an input is unfamiliar past its value at this percentile of the validation behaviour, in any measure
    threshold_percentile: float
    # the reconstruction error at that percentile
    reconstruction_threshold: float
    # the nearest-training-point distance at that percentile
    nearest_threshold: float
    # share flagged at calibration: held-out validation behaviour (should be small)
    validation_flag_rate: float
    # ... behaviour under random actions (should be near 1)
    random_actions_flag_rate: float
    # ... trajectories in the wrong layout with the right shape (should be near 1)
    wrong_layout_flag_rate: float
    # the distance from the domain's dynamics at that percentile
    consistency_threshold: float = float("nan")


@dataclass(frozen=True, eq=False)
class Limits:
    # most lambda values one Extrapolate may ask for
    max_lambdas: int
    # largest |lambda| accepted
    max_abs_lambda: float
    # largest request the server accepts
    max_message_bytes: int
    # most trajectories one batched call may carry (0: a server from before batches)
    max_batch: int = 0


@dataclass(frozen=True, eq=False)
class Info:
    # every served domain
    domains: tuple[DomainInfo, ...]
    # the domain of a request that names none
    default_domain: str
    # the server build
    server_version: str
    # request limits
    limits: Limits

    def domain(self, name: str) -> DomainInfo:
        for d in self.domains:
            if d.name == name:
                return d
        raise KeyError(f"domain {name!r} is not served; served: {[d.name for d in self.domains]}")


@dataclass(frozen=True, eq=False)
class ParsedFeedback:
    # the canonical text of the parsed label, e.g. "reach higher"
    text: str
    # (group, word) per group, e.g. (("x", "none"), ("y", "up"))
    words: tuple[tuple[str, str], ...]

    def as_dict(self) -> dict[str, str]:
        return dict(self.words)


@dataclass(frozen=True, eq=False)
class ClauseReading:
    # the clause as read (lower case) and the phrase its direction came from
    text: str
    phrase: str
    # e.g. "up", "to the left", "stay"; "" for a negated clause
    direction: str
    lam: float
    size: str
    reversed: bool
    negated: bool
    confidence: float
    # "grammar", "rules" or "encoder"
    path: str


@dataclass(frozen=True, eq=False)
class FeedbackReading:
    """How the server read a feedback text (check it before acting on the answer)."""

    # canonical text of the label read, e.g. "move up and to the left"
    label_text: str
    # λ applied along the label's feedback vector (1 = the plain step)
    lam: float
    # small, plain, large or mixed
    size: str
    # the size words that set λ, as written
    size_words: tuple[str, ...]
    # 1 for the grammar and rules; the encoder's calibrated probability otherwise
    confidence: float
    # "grammar", "rules" or "encoder"
    path: str
    clauses: tuple[ClauseReading, ...]
    # what the rules did, e.g. "'less' reverses the direction"
    notes: tuple[str, ...]


@dataclass(frozen=True, eq=False)
class VerificationResult:
    # the server's verdict
    passed: bool
    # one line for people, written by the server
    summary: str
    # states actually reached, (length, state_dim)
    realized: np.ndarray
    # reacher: controls applied, (length - 1, 2) in [-1, 1]; None for nav2d
    actions: np.ndarray | None
    # reacher: rad between decoded and realized joint angles; nav2d: to the snapped path
    tracking_rmse: float
    # final plane position of the decoded trajectory
    decoded_final: Point2 | None
    # final plane position actually reached
    realized_final: Point2 | None
    # final plane position of the trajectory sent
    original_final: Point2 | None
    # realized_final - original_final
    realized_change: Point2 | None
    # unit vector of the direction the feedback asks for, times sign(lambda); (0, 0) for "stay" or lambda 0
    requested_direction: Point2 | None
    # angle between realized_change and requested_direction; 0.0 (unset on the wire) when no direction is asked
    angle_deg: float
    # the largest angle that passes
    angle_threshold_deg: float
    # the change is the one asked for: within the angle threshold and long enough along the direction (the
    # server's summary says by how much), or for "stay" small enough to count as no change
    direction_ok: bool
    # always empty from servers whose nav2d check walks the grid (legal by construction); older servers
    # listed the decoded path's steps that were no legal move
    illegal_steps: tuple[int, ...]
    # always empty likewise; older servers listed the decoded path's states off the grid
    off_grid_states: tuple[int, ...]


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
    # how the feedback text was read; None when no text was sent (or an older server)
    reading: FeedbackReading | None = None

    @property
    def words(self) -> tuple[tuple[str, str], ...]:
        return self.feedback.words

    @property
    def text(self) -> str:
        return self.feedback.text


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


def _familiarity(msg, field: str) -> Familiarity | None:
    if not msg.HasField(field):
        return None
    f = getattr(msg, field)
    return Familiarity(f.reconstruction_error, f.reconstruction_percentile, f.nearest_distance,
                       f.nearest_percentile, f.familiar, f.consistency_error, f.consistency_percentile)


def _calibration(d) -> FamiliarityCalibration | None:
    if not d.HasField("familiarity"):
        return None
    f = d.familiarity
    return FamiliarityCalibration(f.threshold_percentile, f.reconstruction_threshold, f.nearest_threshold,
                                  f.validation_flag_rate, f.random_actions_flag_rate, f.wrong_layout_flag_rate,
                                  f.consistency_threshold)


def info_of(r: pb.InfoResponse) -> Info:
    domains = tuple(
        DomainInfo(
            name=d.name, description=d.description, trajectory_length=d.trajectory_length, dt=d.dt,
            state_fields=tuple(StateField(f.name, f.unit, f.description, f.low, f.high, f.rate_of)
                               for f in d.state_fields),
            word_groups=tuple(WordGroup(g.name, tuple(g.words)) for g in d.word_groups),
            example_feedback=tuple(d.example_feedback), model_version=d.model_version,
            model_sha256=d.model_sha256, embedding_dim=d.embedding_dim, metrics=dict(d.metrics),
            familiarity=_calibration(d), understanding=_understanding(d),
        )
        for d in r.domains
    )
    limits = Limits(r.limits.max_lambdas, r.limits.max_abs_lambda, r.limits.max_message_bytes, r.limits.max_batch)
    return Info(domains, r.default_domain, r.server_version, limits)


def _understanding(d: pb.DomainInfo) -> Understanding | None:
    if not d.HasField("understanding"):
        return None
    u = d.understanding
    return Understanding(u.encoder, u.encoder_version, u.threshold, u.min_similarity,
                         {s.name: (getattr(s, "lambda"), tuple(s.words)) for s in u.sizes}, tuple(u.reversing),
                         tuple(u.needs_context), u.max_words, u.max_clauses, u.sized_moves)


def feedback_of(p: pb.ParsedFeedback) -> ParsedFeedback:
    return ParsedFeedback(p.text, tuple((w.group, w.word) for w in p.words))


PATH_NAMES = {pb.READING_PATH_GRAMMAR: "grammar", pb.READING_PATH_RULES: "rules", pb.READING_PATH_ENCODER: "encoder"}


def reading_of(msg) -> FeedbackReading | None:
    """A response's ``reading`` field -> FeedbackReading; None when unset."""
    if not msg.HasField("reading"):
        return None
    r = msg.reading
    return FeedbackReading(
        label_text=r.label_text, lam=getattr(r, "lambda"), size=r.size, size_words=tuple(r.size_words),
        confidence=r.confidence, path=PATH_NAMES.get(r.path, "unknown"), notes=tuple(r.notes),
        clauses=tuple(ClauseReading(c.text, c.phrase, c.direction, getattr(c, "lambda"), c.size, c.reversed, c.negated,
                                    c.confidence, PATH_NAMES.get(c.path, "unknown")) for c in r.clauses))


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
    return EncodeResult(r.domain, from_tensor(r.embedding), feedback_of(r.feedback) if r.HasField("feedback") else None,
                        _familiarity(r, "familiarity"), reading=reading_of(r))


def adjust_of(r: pb.AdjustResponse) -> AdjustResult:
    return AdjustResult(
        domain=r.domain, trajectory=from_tensor(r.trajectory), feedback=feedback_of(r.feedback),
        point_before=from_tensor(r.point_before), point_after=from_tensor(r.point_after),
        verification=_verification(r), recording=r.recording or None,
        familiarity=_familiarity(r, "familiarity"), decoding=DECODING_NAMES.get(r.decoding, "plain"),
        reading=reading_of(r),
    )


def describe_of(r: pb.DescribeResponse) -> DescribeResult:
    return DescribeResult(
        domain=r.domain, text=r.text, feedback=feedback_of(r.feedback),
        distributions=tuple(GroupDistribution(d.group, tuple(d.words), np.asarray(d.probabilities, np.float32))
                            for d in r.distributions),
        confidence=r.confidence, point_before=from_tensor(r.point_before), point_after=from_tensor(r.point_after),
        recording=r.recording or None, familiarity_before=_familiarity(r, "familiarity_before"),
        familiarity_after=_familiarity(r, "familiarity_after"),
    )


def extrapolate_of(r: pb.ExtrapolateResponse) -> ExtrapolateResult:
    steps = tuple(
        # "lambda" is a Python keyword, so the field is read by name
        ExtrapolationStep(lam=getattr(s, "lambda"), trajectory=from_tensor(s.trajectory),
                          point=from_tensor(s.point), final_position=_point2(s, "final_position"),
                          verification=_verification(s))
        for s in r.steps
    )
    return ExtrapolateResult(r.domain, feedback_of(r.feedback), steps, r.recording or None,
                             _familiarity(r, "familiarity"), DECODING_NAMES.get(r.decoding, "plain"),
                             reading=reading_of(r))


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
