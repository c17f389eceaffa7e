"""What a server serves (its Info answer): each domain's shapes, vocabulary, model and how it reads and flags
input, the default domain, the server build and its request limits.
"""

from __future__ import annotations

from dataclasses import dataclass

from clients.results.ask import StepSize, step_size_of
from clients.results.familiarity import FamiliarityCalibration, calibration_of
from clients.results.input import InputRules, input_rules_in
from clients.results.reading import Understanding, understanding_of
from nudge.layout import StateField
from nudge.v1 import nudge_pb2 as pb
from nudge.vocab import WordGroup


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
    understanding: Understanding | None = None
    # the unit of asks and of every distance in words ("cm", "cells"), display units per plane unit (reacher
    # 100: metres -> cm), and the plane point feedback speaks of ("fingertip", "agent"); "" / 0 from a server
    # from before asks
    display_unit: str = ""
    display_scale: float = 0.0
    plane_point: str = ""
    # one unsized feedback step per direction, in display units
    step_sizes: tuple[StepSize, ...] = ()
    # how a sized ask is judged: |realized length - asked| <= max(fraction * asked, min) (display units), its
    # direction within direction_tolerance_deg; all 0 where moves are whole units (exact)
    length_tolerance_fraction: float = 0.0
    length_tolerance_min: float = 0.0
    direction_tolerance_deg: float = 0.0
    # a sized ask must be whole display units (nav2d cells)
    whole_units: bool = False
    # the most Extrapolate steps (λ values) one answer can carry within max_message_bytes, unverified and
    # verified (0: a server that does not say)
    max_extrapolate_steps: int = 0
    max_verified_extrapolate_steps: int = 0
    # how a request's own trajectory (any length, rate, unit) is resampled to this domain's; None from a
    # server from before that
    input_rules: InputRules | None = None

    @property
    def state_shape(self) -> tuple[int, int]:
        return (self.trajectory_length, len(self.state_fields))

    def length_tolerance(self, asked: float) -> float:
        """How far (display units) a sized ask of length ``asked`` may be realized from it and pass; 0 where
        moves are whole units (exact)."""
        return max(self.length_tolerance_fraction * abs(asked), self.length_tolerance_min)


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
    # most earlier turns one conversation turn may carry (0: a server from before conversations)
    max_turns: int = 0
    # largest encoded conversation one turn may carry, bytes
    max_conversation_bytes: int = 0
    # most items of a batched call with `record` set
    max_recorded_batch: int = 0
    # FetchRecording streams served at once, and the seconds one may take to be read to its end
    max_fetch_streams: int = 0
    fetch_stream_seconds: float = 0.0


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


def info_of(r: pb.InfoResponse) -> Info:
    domains = tuple(
        DomainInfo(
            name=d.name, description=d.description, trajectory_length=d.trajectory_length, dt=d.dt,
            state_fields=tuple(StateField(f.name, f.unit, f.description, f.low, f.high, f.rate_of, f.period,
                                          f.wrap_limit, tuple((u.name, u.per_field_unit) for u in f.input_units))
                               for f in d.state_fields),
            word_groups=tuple(WordGroup(g.name, tuple(g.words)) for g in d.word_groups),
            example_feedback=tuple(d.example_feedback), model_version=d.model_version,
            model_sha256=d.model_sha256, embedding_dim=d.embedding_dim, metrics=dict(d.metrics),
            familiarity=calibration_of(d), understanding=understanding_of(d),
            display_unit=d.display_unit, display_scale=d.display_scale, plane_point=d.plane_point,
            step_sizes=tuple(step_size_of(s) for s in d.step_sizes),
            length_tolerance_fraction=d.length_tolerance_fraction, length_tolerance_min=d.length_tolerance_min,
            direction_tolerance_deg=d.direction_tolerance_deg, whole_units=d.whole_units,
            max_extrapolate_steps=d.max_extrapolate_steps, max_verified_extrapolate_steps=d.max_verified_extrapolate_steps,
            input_rules=input_rules_in(d),
        )
        for d in r.domains
    )
    limits = Limits(r.limits.max_lambdas, r.limits.max_abs_lambda, r.limits.max_message_bytes, r.limits.max_batch,
                    r.limits.max_turns, r.limits.max_conversation_bytes, r.limits.max_recorded_batch,
                    r.limits.max_fetch_streams, r.limits.fetch_stream_seconds)
    return Info(domains, r.default_domain, r.server_version, limits)
