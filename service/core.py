"""The service's pure core: numpy in, numpy out; no gRPC here.

Encode, Adjust, Describe and Extrapolate of the paper (§3-4) over the served :class:`DomainModel` s, with
optional verification (``service.verify``) and recording (``service.recording``) handed in by the server.

Speed: each feedback label's vector E_l(f) is computed once at start for every label of the domain (the
vocabulary is small: 9 labels for reacher, 3600 for nav2d), and parsed texts are cached, so Adjust runs two
graphs per call (E_tau, then D_tau) and Describe two (E_tau on both trajectories in one batch, then D_l).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from nudge.domains import DEFAULT_DOMAIN, Domain, get_domain
from nudge.errors import InvalidInput, NudgeError, UnknownDomain
from nudge.vocab import Label

if TYPE_CHECKING:  # the core takes loaded models; it needs no onnxruntime itself
    from service.models import DomainModel

MAX_LAMBDAS = 64
"""Most λ values one Extrapolate call may ask for (each one is a decode, and a simulation when verified)."""
MAX_ABS_LAMBDA = 10.0
"""Largest |λ| accepted: far beyond it points leave the region the decoder was trained on (reacher: 10
feedback steps of 5 cm already cross the 20 cm target disk)."""
PARSE_CACHE = 4096
"""Distinct feedback texts remembered per process (only texts that parsed; errors are never cached)."""


class NotReady(Exception):
    """The server has not finished loading its models (gRPC UNAVAILABLE: retry)."""


class CallEnded(Exception):
    """The client cancelled the call or its deadline passed while the server was working on it."""


Alive = Callable[[], bool]
"""Asked between expensive steps; False stops the call with :class:`CallEnded`."""


@dataclass(frozen=True)
class Feedback:
    label: Label
    # one word index per group
    text: str
    # canonical text of the label, e.g. "reach higher"
    words: tuple[tuple[str, str], ...]
    # (group, word) per group
    vector: np.ndarray
    # E_l(f), (D,) float32


@dataclass
class Adjusted:
    domain: str
    feedback: Feedback
    trajectory: np.ndarray
    # D_tau(E_tau(tau) + E_l(f)), (T, S)
    point_before: np.ndarray
    # E_tau(tau), (D,)
    point_after: np.ndarray
    # E_tau(tau) + E_l(f), (D,)
    verification: Any = None
    # service.verify.Verification or None
    recording: str = ""
    # path of the .rrd written, "" when none


@dataclass
class Described:
    domain: str
    feedback: Feedback
    # the most likely label (its vector is E_l of that label)
    distributions: dict[str, np.ndarray]
    # group name -> probabilities over the group's words
    confidence: float
    # product over groups of the chosen word's probability
    point_before: np.ndarray
    point_after: np.ndarray
    recording: str = ""


@dataclass
class Extrapolated:
    domain: str
    feedback: Feedback
    lambdas: np.ndarray
    # (n,) float64
    trajectories: np.ndarray
    # (n, T, S)
    points: np.ndarray
    # (n, D): E_tau(tau) + lambda E_l(f)
    final_positions: np.ndarray
    # (n, 2) on the domain's plane
    verifications: list
    # one Verification per lambda, or [] when not verified
    point_before: np.ndarray
    recording: str = ""


@dataclass(frozen=True)
class Limits:
    max_lambdas: int = MAX_LAMBDAS
    # see MAX_LAMBDAS
    max_abs_lambda: float = MAX_ABS_LAMBDA
    # see MAX_ABS_LAMBDA


class Served:
    """One domain's model plus what the core precomputes for it."""

    def __init__(self, model: DomainModel):
        self.model = model
        self.domain: Domain = model.domain
        layout = self.domain.layout
        # per-column bounds, broadcast over (T, S): one vectorized range check (NaN fails it too)
        self.low = np.array([f.low for f in layout.fields], np.float32)
        self.high = np.array([f.high for f in layout.fields], np.float32)
        labels = self.domain.all_labels()
        vectors = model.feedback_encoder(self.domain.vocab.bag_of_words(labels))  # (n_labels, D)
        self.vectors = {label: vectors[i] for i, label in enumerate(labels)}
        self.feedback_of = functools.lru_cache(maxsize=PARSE_CACHE)(self._feedback_of)

    def _feedback_of(self, text: str) -> Feedback:
        label = self.domain.parse(text)
        vocab = self.domain.vocab
        words = tuple((g.name, g.words[k]) for g, k in zip(vocab.groups, label))
        return Feedback(label, self.domain.render(label), words, self.vectors[label])

    def feedback_of_label(self, label: Label) -> Feedback:
        return self._feedback_of(self.domain.render(label))

    def trajectory(self, x: np.ndarray, what: str = "trajectory") -> np.ndarray:
        """Fast check of a (T, S) trajectory; on any failure the layout's own check words the error."""
        if x.shape != self.domain.layout.shape or not ((x >= self.low) & (x <= self.high)).all():
            self.domain.layout.validate(x, what=what)
        return x


class Core:
    def __init__(self, models: dict[str, DomainModel], *, verify: Callable | None = None,
                 recorder: Any = None, record_all: bool = False, limits: Limits = Limits()):
        if not models:
            raise ValueError("the core needs at least one domain model")
        self.served = {name: Served(m) for name, m in models.items()}
        self.verify_fn = verify
        # service.verify.verify(domain, original, decoded, label, scale) -> Verification
        self.recorder = recorder
        # service.recording.Recorder, or None when recordings are off
        self.record_all = record_all
        self.limits = limits

    # --- lookup -------------------------------------------------------------------------------------

    def get(self, name: str) -> Served:
        served = self.served.get(name or DEFAULT_DOMAIN)
        if served is None:
            get_domain(name)  # raises UnknownDomain, naming this build's domains, for names it does not know
            raise UnknownDomain(f"domain {name or DEFAULT_DOMAIN!r} is not served here; served domains are "
                                f"{sorted(self.served)}")
        return served

    # --- the four calls -----------------------------------------------------------------------------

    def encode_trajectory(self, domain: str, trajectory: np.ndarray) -> np.ndarray:
        s = self.get(domain)
        return s.model.trajectory_encoder(s.trajectory(trajectory)[None])[0]

    def encode_feedback(self, domain: str, text: str) -> Feedback:
        return self.get(domain).feedback_of(text)

    def adjust(self, domain: str, trajectory: np.ndarray, text: str, *, verify: bool = False,
               record: bool = False, alive: Alive | None = None) -> Adjusted:
        s = self.get(domain)
        tau = s.trajectory(trajectory)
        fb = s.feedback_of(text)
        before = s.model.trajectory_encoder(tau[None])  # (1, D)
        after = before + fb.vector
        out = Adjusted(s.domain.name, fb, s.model.trajectory_decoder(after)[0], before[0], after[0])
        if verify:
            check_alive(alive)
            out.verification = self._verify(s, tau, out.trajectory, fb.label, 1.0)
        if self._recording(record):
            check_alive(alive)
            out.recording = str(self.recorder.adjust(
                domain=s.domain.name, original=tau, adjusted=out.trajectory,
                realized=None if out.verification is None else out.verification.realized,
                point_before=out.point_before, point_after=out.point_after, feedback_vector=fb.vector,
                feedback_text=fb.text, words=fb.words,
                summary="" if out.verification is None else out.verification.summary))
        return out

    def describe(self, domain: str, before: np.ndarray, after: np.ndarray, *, record: bool = False,
                 alive: Alive | None = None) -> Described:
        s = self.get(domain)
        pair = np.stack([s.trajectory(before, "before"), s.trajectory(after, "after")])  # (2, T, S)
        points = s.model.trajectory_encoder(pair)  # (2, D)
        probs = s.model.feedback_decoder(points[1:] - points[:1])[0]  # (V,)
        vocab = s.domain.vocab
        label = tuple(int(k) for k in vocab.argmax(probs)[0])
        distributions = {g.name: probs[sl] for g, sl in zip(vocab.groups, vocab.slices)}
        confidence = math.prod(float(probs[sl][k]) for sl, k in zip(vocab.slices, label))
        out = Described(s.domain.name, s.feedback_of_label(label), distributions, confidence, points[0], points[1])
        if self._recording(record):
            check_alive(alive)
            out.recording = str(self.recorder.describe(
                domain=s.domain.name, before=pair[0], after=pair[1], point_before=points[0],
                point_after=points[1], text=out.feedback.text, distributions=distributions,
                confidence=confidence))
        return out

    def extrapolate(self, domain: str, trajectory: np.ndarray, text: str, *, lambdas=None, lambda_range=None,
                    verify: bool = False, record: bool = False, alive: Alive | None = None) -> Extrapolated:
        s = self.get(domain)
        tau = s.trajectory(trajectory)
        fb = s.feedback_of(text)
        lam = self.resolve_lambdas(lambdas, lambda_range)
        before = s.model.trajectory_encoder(tau[None])  # (1, D)
        points = (before + lam[:, None].astype(np.float32) * fb.vector).astype(np.float32)  # (n, D)
        trajectories = s.model.trajectory_decoder(points)  # (n, T, S)
        out = Extrapolated(s.domain.name, fb, lam, trajectories, points, s.domain.final_position(trajectories),
                           [], before[0])
        if verify:
            for k in range(len(lam)):
                check_alive(alive)
                out.verifications.append(self._verify(s, tau, trajectories[k], fb.label, float(lam[k])))
        if self._recording(record):
            check_alive(alive)
            realized = np.stack([v.realized for v in out.verifications]) if out.verifications else None
            out.recording = str(self.recorder.extrapolate(
                domain=s.domain.name, original=tau, lambdas=lam, trajectories=trajectories, realized=realized,
                points=points, point_before=before[0], feedback_vector=fb.vector, feedback_text=fb.text,
                words=fb.words))
        return out

    # --- helpers ------------------------------------------------------------------------------------

    def resolve_lambdas(self, lambdas, lambda_range) -> np.ndarray:
        """Exactly one of a list or a (start, stop, count) range -> the λ values, checked against limits."""
        lim = self.limits
        expected = (f"set either `lambdas` (1 to {lim.max_lambdas} values) or `range` (start, stop, count with "
                    f"1 <= count <= {lim.max_lambdas}), each |lambda| <= {lim.max_abs_lambda}")
        has_list = lambdas is not None and len(lambdas) > 0
        if has_list == (lambda_range is not None):
            raise InvalidInput(("both lambdas and range are set" if has_list else "no lambdas given") + f"; {expected}")
        if has_list:
            lam = np.asarray(lambdas, np.float64)
            if len(lam) > lim.max_lambdas:
                raise InvalidInput(f"{len(lam)} lambdas asked for; at most {lim.max_lambdas} per call")
        else:
            start, stop, count = lambda_range
            if not 1 <= count <= lim.max_lambdas:
                raise InvalidInput(f"range count is {count}; expected 1 <= count <= {lim.max_lambdas}")
            if not (math.isfinite(start) and math.isfinite(stop)):
                raise InvalidInput(f"range start/stop are {start}, {stop}; expected finite numbers, {expected}")
            lam = np.linspace(start, stop, int(count))
        bad = ~np.isfinite(lam) | (np.abs(lam) > lim.max_abs_lambda)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise InvalidInput(f"lambda {lam[i]} (index {i}) is out of range; expected finite with |lambda| <= "
                               f"{lim.max_abs_lambda}")
        return lam

    def _verify(self, s: Served, original, decoded, label, scale: float):
        if self.verify_fn is None:
            raise NudgeError("verification is not available on this server")
        return self.verify_fn(s.domain, original, decoded, label, scale=scale)

    def _recording(self, asked: bool) -> bool:
        if not (asked or self.record_all):
            return False
        if self.recorder is None:
            raise NudgeError("recording was asked for but this server has no recordings directory")
        return True


def check_alive(alive: Alive | None) -> None:
    if alive is not None and not alive():
        raise CallEnded()
