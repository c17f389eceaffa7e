"""The service's pure engine: numpy in, numpy out; no gRPC here.

Encode, Adjust, Describe and Extrapolate of the paper (§3-4) over the served :class:`DomainModel` s, with
optional verification (``service.verify``) and recording (``service.recording``) handed in by the server.
The transport resolves a request's domain once (:meth:`Engine.served_for`) and hands the :class:`Served`
to every call; each call checks its trajectories once, against the domain's layout.

This module reads top to bottom: the limits, the results, :class:`Served` (one domain's model and what is
precomputed for it), then :class:`Engine` with the four calls on one item each and what they share. The
batched paths (``adjust_batch`` and its siblings, one graph call per network for the whole batch) are
:class:`service.batches.BatchCalls`, which the engine mixes in.

Adjust and Extrapolate answer with anchored decoding by default (:mod:`nudge.anchoring`): the returned
trajectories start at the request's first state, so verification executes them from where the caller's
robot is. Every trajectory a call reads gets a :class:`nudge.familiarity.Familiarity`.

Feedback text is read by :class:`nudge.text.reader.Reader` (the grammar, then the rules and the sentence
encoder): a text's :class:`Feedback` carries its reading and its vector already scaled by the λ its size
words ask for, which Adjust adds as it is and Extrapolate multiplies by each of its own λ.

Speed: each feedback label's :class:`Feedback` (its text, words and vector E_l(f)) is built once at start
for every label of the domain (the vocabulary is small: 9 labels for reacher, 3600 for nav2d), and parsed
texts are cached, so Adjust runs two graphs per call (E_tau, then D_tau on z and z + v in one batch: the
reconstruction D_tau(z) serves both anchoring and familiarity), or one where the export has the fused
Adjust graph (:meth:`Served.adjusted`, ``service/fused.py``: the same answers), and Describe three (E_tau on
both trajectories in one batch, D_tau on both points, D_l).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable, Protocol

import numpy as np

from nudge import error_prediction as errors
from nudge import familiarity as fam
from nudge.anchoring import anchor
from nudge.domains import DEFAULT_DOMAIN, Domain, get_domain
from nudge.asks import Ask, decompose, measured, nominal, render
from nudge.conversation import MAX_CONVERSATION_BYTES, MAX_TURNS
from nudge.errors import InvalidInput, NudgeError, UnknownDomain
from nudge.feedback import Move
from nudge.realization import (CORRECTION_ITERATIONS, CORRECTION_SECONDS, LoopLimits, Realization, correct,
                               realize)
from nudge.text import sizes as mag
from nudge.text.reader import STRICT_CONFIDENCE, Reader, Reading
from nudge.text.rules import WORDS_OF
from nudge.vocab import Label
from service.batches import BatchCalls
from service.steps import step_sizes
from service.verify import judge_execution

if TYPE_CHECKING:  # the engine takes loaded models and a recorder; it needs neither onnxruntime nor rerun
    from service.models import DomainModel
    from service.recording.deferred import DeferredRecorder
    from nudge.text.encoder import TextEncoder
    from service.verify import Verification
    from nudge.conversation import Turn

MAX_LAMBDAS = 64
"""Most λ values one Extrapolate call may ask for (each one is a decode, and a simulation when verified)."""
MAX_ABS_LAMBDA = 10.0
"""Largest |λ| accepted: far beyond it points leave the region the decoder was trained on (reacher: 10
feedback steps of 5 cm already cross the 20 cm target disk)."""
MAX_BATCH = 64
"""Default of the most trajectories one batched call may carry (the server's --max-batch sets it)."""
PARSE_CACHE = 4096
"""Distinct feedback texts remembered per served domain (only texts that parsed; errors are never cached).
Each key is at most ``Limits.max_feedback_chars`` long (checked before the cache), so the cache is bounded
in bytes too: 4096 x 256 characters is about 1 MB."""
MAX_FEEDBACK_CHARS = 256
"""Default longest feedback text (``--max-feedback-chars``): the longest text either grammar reads is
under 60 characters."""
MAX_DOMAIN_CHARS = 64
"""Longest domain name read from a request (domain names are short words)."""
DECODINGS = ("anchored", "plain")
"""How Adjust and Extrapolate decode: anchored at the request's start (the default), or the paper's (the
engine needs no wire types; nudge.wire.DECODINGS maps these names to the proto's enum)."""


class NotReady(Exception):
    """The server has not finished loading its models (gRPC UNAVAILABLE: retry)."""


class CallEnded(Exception):
    """The client cancelled the call or its deadline passed while the server was working on it."""


Alive = Callable[[], bool]
"""Asked between expensive steps; False stops the call with :class:`CallEnded`."""


class Verify(Protocol):
    """``service.verify.verify``: executes ``decoded`` and judges its change from ``original``."""

    def __call__(self, domain: Domain, original: np.ndarray, decoded: np.ndarray, label: Label,
                 scale: float = 1.0) -> Verification: ...


class VerifyMany(Protocol):
    """``service.verify.verify_many``: executes every decoded trajectory together and judges each."""

    def __call__(self, domain: Domain, originals: np.ndarray, decoded: np.ndarray, labels: list[Label],
                 scales: list[float], checkpoint: Callable[[], None] | None = None,
                 asked: list | None = None) -> list[Verification]: ...


@dataclass(frozen=True)
class Feedback:
    # one word index per group
    label: Label
    # canonical text of the label, e.g. "reach higher"
    text: str
    # (group, word) per group
    words: tuple[tuple[str, str], ...]
    # E_l(f), (D,) float32; for a read text, times its λ (or the sum of its clauses' λ_i E_l(f_i))
    vector: np.ndarray
    # how the text was read (None for a label's own Feedback, as Describe answers it)
    reading: Reading | None = None
    # λ along E_l(label) that ``vector`` holds: the reading's size (1 for a label's own Feedback)
    lam: float = 1.0
    # the change asked for in display units (nudge.asks); None for a label's own Feedback
    ask: Ask | None = None


@dataclass
class Adjusted:
    # the domain's name, as answers carry it
    domain: str
    feedback: Feedback
    # the adjusted behaviour, (T, S): anchored, tau + A(D_tau(z + v) - D_tau(z)), or plain, D_tau(z + v)
    trajectory: np.ndarray
    # E_tau(tau), (D,)
    point_before: np.ndarray
    # E_tau(tau) + E_l(f), (D,)
    point_after: np.ndarray
    # how familiar tau is to the model
    familiarity: fam.Familiarity
    # "anchored" or "plain"
    decoding: str
    # None when not asked for
    verification: Verification | None = None
    # path of the .rrd written, "" when none
    recording: str = ""
    # how a sized ask was met in execution, or how a verified unsized one whose first decoding failed was
    # corrected there (nudge.realization); None otherwise
    realization: Realization | None = None
    # a conversation's turn, for the client to append (service.turns); None outside a conversation
    turn: Turn | None = None


@dataclass
class Described:
    # the domain's name, as answers carry it
    domain: str
    # the most likely label (its vector is E_l of that label)
    feedback: Feedback
    # group name -> probabilities over the group's words
    distributions: dict[str, np.ndarray]
    # product over groups of the chosen word's probability
    confidence: float
    # E_tau(before), (D,)
    point_before: np.ndarray
    # E_tau(after), (D,)
    point_after: np.ndarray
    # how familiar each trajectory is to the model
    familiarity_before: fam.Familiarity
    familiarity_after: fam.Familiarity
    # path of the .rrd written, "" when none
    recording: str = ""
    # the measured change of the final position, display units, as a sized ask Adjust accepts back
    change: Ask | None = None
    # the change in words with its size: "reach higher by about 4.8 cm" (nav2d: exact cells)
    sized_text: str = ""


@dataclass
class Extrapolated:
    # the domain's name, as answers carry it
    domain: str
    feedback: Feedback
    # (n,) float64
    lambdas: np.ndarray
    # (n, T, S), decoded as ``decoding`` says
    trajectories: np.ndarray
    # (n, D): E_tau(tau) + lambda E_l(f)
    points: np.ndarray
    # (n, 2) on the domain's plane
    final_positions: np.ndarray
    # one Verification per lambda, or [] when not verified
    verifications: list[Verification]
    # E_tau(tau), (D,)
    point_before: np.ndarray
    # how familiar tau is to the model
    familiarity: fam.Familiarity
    # "anchored" or "plain"
    decoding: str
    # path of the .rrd written, "" when none
    recording: str = ""


@dataclass(frozen=True)
class Limits:
    # see MAX_LAMBDAS
    max_lambdas: int = MAX_LAMBDAS
    # see MAX_ABS_LAMBDA
    max_abs_lambda: float = MAX_ABS_LAMBDA
    # see MAX_FEEDBACK_CHARS; checked before parsing, the cache and the did-you-mean lookup
    max_feedback_chars: int = MAX_FEEDBACK_CHARS
    # most trajectories (or pairs) in one batched call; the server's --max-batch
    max_batch: int = MAX_BATCH
    # most earlier turns one conversation turn may carry (nudge.conversation)
    max_turns: int = MAX_TURNS
    # largest encoded conversation one turn may carry, bytes
    max_conversation_bytes: int = MAX_CONVERSATION_BYTES
    # wall-clock seconds of a failed first decoding's correction (nudge.realization.CORRECTION_SECONDS)
    correction_seconds: float = CORRECTION_SECONDS


class Observer(Protocol):
    """Told of each verification's outcome (service.ops.metrics counts the pass rate)."""

    def verified(self, domain: str, passed: bool) -> None: ...


class Served:
    """One domain's model plus what the engine precomputes for it."""

    def __init__(self, model: DomainModel, text_encoder: TextEncoder | None = None):
        self.model = model
        self.domain: Domain = model.domain
        layout = self.domain.layout
        # per-column bounds, broadcast over (T, S): one vectorized range check (NaN fails it too)
        self.low = np.array([f.low for f in layout.fields], np.float32)
        self.high = np.array([f.high for f in layout.fields], np.float32)
        labels = self.domain.all_labels()
        vocab = self.domain.vocab
        vectors = model.feedback_encoder(vocab.bag_of_words(labels))  # (n_labels, D)
        # every label's Feedback, built once: Describe reads it by label, parsing by the text's label
        self.by_label: dict[Label, Feedback] = {
            label: Feedback(label, self.domain.render(label),
                            tuple((g.name, g.words[k]) for g, k in zip(vocab.groups, label)), vectors[i])
            for i, label in enumerate(labels)}
        # the grammar first, then the rules and the sentence encoder (nudge.text.reader)
        self.reader = Reader(self.domain, text_encoder)
        # the one cache of parsed texts (bounded; texts that fail to parse raise and are not cached)
        self.feedback = functools.lru_cache(maxsize=PARSE_CACHE)(self._parse)
        # each feedback direction's one-step size, nominal and as decoded (Info states them)
        self.step_sizes = step_sizes(self)

    def _parse(self, text: str) -> Feedback:
        return self.feedback_of(self.reader.read(text))

    def feedback_of_ask(self, ask: Ask) -> Feedback:
        """A structured ask sent instead of text, as a Feedback (its reading says so)."""
        d = self.domain
        if ask.sized:
            parts = decompose(d, ask)
        else:
            signs = ask.signs()
            label = d.label_of_moves([Move(WORDS_OF[v][axis], 1 if d.sized_moves else None)
                                      for axis, v in enumerate(signs) if v])
            parts = ((label, ask.steps),)
            ask = nominal(d, label, ask.steps)
        shown = render(ask, d.display_unit, whole=d.sized_moves)
        reading = Reading(parts[0][0], parts, mag.PLAIN, (), 1.0, "ask",
                          notes=(f"a structured ask: {shown}" + ("" if ask.sized else f", unsized at λ {ask.steps:g}"),),
                          ask=ask)
        return self.feedback_of(reading)

    def feedback_of(self, reading: Reading) -> Feedback:
        fb = self.by_label[reading.label]
        vector = sum(lam * self.by_label[label].vector for label, lam in reading.parts).astype(np.float32)
        # λ along the label's own vector: its size, or for clauses of different sizes the length ratio
        norm = float(np.linalg.norm(fb.vector))
        if len(reading.parts) == 1:
            lam = reading.parts[0][1]
        else:
            lam = float(np.linalg.norm(vector)) / norm if norm else 1.0
        return Feedback(fb.label, fb.text, fb.words, vector, reading, lam, reading.ask)

    def trajectory(self, x: np.ndarray, what: str = "trajectory") -> np.ndarray:
        """The one check of a (T, S) float32 trajectory; on any failure the layout's own check words the error."""
        if x.shape != self.domain.layout.shape or not ((x >= self.low) & (x <= self.high)).all():
            self.domain.layout.validate(x, what=what)
        return x

    def trajectories(self, xs: np.ndarray, limit: int, what: str = "trajectory") -> np.ndarray:
        """The one check of a (B, T, S) float32 batch, 1 <= B <= ``limit``; a bad item's error names its index."""
        shape = self.domain.layout.shape
        if xs.ndim != len(shape) + 1 or xs.shape[1:] != shape:
            raise InvalidInput(f"{what} has shape {list(xs.shape)}; expected {list(shape)} or a batch "
                               f"[batch, {', '.join(map(str, shape))}]")
        if not 1 <= len(xs) <= limit:
            raise InvalidInput(f"{what} holds a batch of {len(xs)}; expected 1 to {limit} (Info: limits.max_batch)")
        if not ((xs >= self.low) & (xs <= self.high)).all():
            for i, x in enumerate(xs):
                self.trajectory(x, f"{what}[{i}]")
        return xs

    def familiarity(self, trajectories: np.ndarray, reconstructed: np.ndarray, points: np.ndarray
                    ) -> list[fam.Familiarity]:
        """(n, T, S) inputs, D_tau of their points (n, T, S), the points (n, D) -> one Familiarity each."""
        return fam.score(self.model.familiarity, trajectories, reconstructed, points,
                         self.domain.consistency(trajectories))

    def predict_adjust(self, familiarity: list[fam.Familiarity], taus: np.ndarray, before: np.ndarray,
                       after: np.ndarray, decoded_to: np.ndarray, returned: np.ndarray, labels, lams,
                       returned_consistency: np.ndarray | None = None, returned_points: np.ndarray | None = None
                       ) -> list[fam.Familiarity]:
        """Each Adjust's familiarity with P(its verification fails) (nudge.error_prediction). The domain's
        consistency of ``returned`` and E_tau of it (the cycle error's points), when the caller has them;
        else computed here (one more E_tau call)."""
        if returned_points is None:
            returned_points = self.model.trajectory_encoder(np.asarray(returned, np.float32))
        x = errors.adjust_features(self.domain, self.model.familiarity, familiarity, taus, decoded_to, returned,
                                   returned_points, before, after, labels, lams, returned_consistency)
        return errors.attach(familiarity, *self.model.error_predictor.predict("adjust", x), "adjust")

    def predict_describe(self, familiarity_before: list[fam.Familiarity], familiarity_after: list[fam.Familiarity],
                         probs: np.ndarray, befores: np.ndarray, afters: np.ndarray, recon_before: np.ndarray,
                         recon_after: np.ndarray) -> tuple[list[fam.Familiarity], list[fam.Familiarity]]:
        """Both inputs' familiarity of each pair with P(its description is wrong), the same on both."""
        x = errors.describe_features(self.domain, self.model.familiarity, familiarity_before, familiarity_after,
                                     probs, befores, afters, recon_before, recon_after)
        p, flagged = self.model.error_predictor.predict("describe", x)
        return (errors.attach(familiarity_before, p, flagged, "describe"),
                errors.attach(familiarity_after, p, flagged, "describe"))

    def adjusted(self, taus: np.ndarray, vectors: np.ndarray, decoding: str, labels, lams
                 ) -> tuple[np.ndarray, np.ndarray, list[fam.Familiarity]]:
        """Adjust's graphs: (B, T, S) checked inputs, their feedback vectors (B, D), labels and λs -> z (B, D),
        the decoded behaviours (B, T, S) and each input's familiarity with P(its Adjust fails). One run of the
        fused graph where the export has it (service.fused: the same answers), else E_tau, D_tau on
        [z; z + v], anchoring and the error in numpy."""
        self.check_decoding(decoding)
        fused = self.model.adjust
        n = len(taus)
        returned_points = None  # E_tau(adjusted): the fused graph's, or the error predictor's own call
        if fused is not None:
            before, adjusted, moved, errs, returned_points = fused(taus, vectors, decoding)
        else:
            before = self.model.trajectory_encoder(taus)  # (B, D)
            decoded = self.model.trajectory_decoder(np.concatenate([before, before + vectors]).astype(np.float32))
            recon, moved = decoded[:n], decoded[n:]
            adjusted = moved if decoding == "plain" else anchor(self.domain.layout, taus, recon, moved)
            errs = fam.reconstruction_errors(taus, recon, self.model.familiarity.scale)
        # the inputs' consistency (familiarity) and the answers' (the error predictor) in one call
        consistency = self.domain.consistency(np.concatenate([taus, adjusted]))
        familiarity = fam.score_errors(self.model.familiarity, errs, before, consistency[:n])
        familiarity = self.predict_adjust(familiarity, taus, before, before + vectors, moved, adjusted, labels, lams,
                                          consistency[n:], returned_points)
        return before, adjusted, familiarity

    @staticmethod
    def check_decoding(decoding: str) -> None:
        """A call's decoding is one of :data:`DECODINGS`."""
        if decoding not in DECODINGS:
            raise InvalidInput(f"decoding {decoding!r} is not one of {DECODINGS}")

    def decode(self, tau: np.ndarray, before: np.ndarray, points: np.ndarray, decoding: str,
               predict: Feedback | None = None) -> tuple[np.ndarray, fam.Familiarity]:
        """tau (T, S), its point (1, D), target points (n, D) -> the n decoded behaviours (n, T, S) and tau's
        familiarity; one decoder call for D_tau(z) and every target point. ``predict``: an Adjust's
        feedback (one target point), whose failure the familiarity then predicts."""
        self.check_decoding(decoding)
        decoded = self.model.trajectory_decoder(np.concatenate([before, points]).astype(np.float32))  # (1+n, T, S)
        familiarity = self.familiarity(tau[None], decoded[:1], before)[0]
        out = decoded[1:] if decoding == "plain" else anchor(self.domain.layout, tau, decoded[0], decoded[1:])
        if predict is not None:
            familiarity = self.predict_adjust([familiarity], tau[None], before, points, decoded[1:], out,
                                              [predict.label], [predict.lam])[0]
        return out, familiarity


class Engine(BatchCalls):
    """The four calls, each on one item (its batched paths: :class:`service.batches.BatchCalls`)."""

    # what the batched paths answer with (service.batches imports nothing from this module)
    Adjusted, Described, Extrapolated = Adjusted, Described, Extrapolated

    def __init__(self, models: dict[str, DomainModel], *, verify: Verify | None = None,
                 recorder: DeferredRecorder | None = None, record_all: bool = False, allow_recording: bool = True,
                 limits: Limits = Limits(), observer: Observer | None = None,
                 text_encoder: TextEncoder | None = None, verify_many: VerifyMany | None = None):
        if not models:
            raise ValueError("the engine needs at least one domain model")
        # reads free text the grammar cannot (nudge.text.encoder); None: the grammar alone
        self.text_encoder = text_encoder
        self.served = {name: Served(m, text_encoder) for name, m in models.items()}
        # service.verify.verify, or None when this server does not verify
        self.verify_fn = verify
        # service.verify.verify_many (executes many at once), or None: then verify_fn one by one
        self.verify_many_fn = verify_many
        # writes the .rrd files, or None when recordings are off
        self.recorder = recorder
        self.record_all = record_all
        # whether a call may ask for a recording (record_all records every call either way)
        self.allow_recording = allow_recording
        self.limits = limits
        # told of each verification (the server's metrics), or None
        self.observer = observer

    def served_for(self, name: str) -> Served:
        """The served domain a request names ("" = the default); the transport asks once per call."""
        served = self.served.get(name or DEFAULT_DOMAIN)
        if served is None and len(name) > MAX_DOMAIN_CHARS:
            raise UnknownDomain(f"domain name has {len(name)} characters (at most {MAX_DOMAIN_CHARS}); served "
                                f"domains are {sorted(self.served)}")
        if served is None:
            get_domain(name)  # raises UnknownDomain, naming this build's domains, for names it does not know
            raise UnknownDomain(f"domain {name or DEFAULT_DOMAIN!r} is not served here; served domains are "
                                f"{sorted(self.served)}")
        return served

    # --- the four calls -----------------------------------------------------------------------------

    def encode_trajectory(self, s: Served, trajectory: np.ndarray) -> tuple[np.ndarray, fam.Familiarity]:
        """-> E_tau(tau) (D,) and how familiar tau is."""
        tau = s.trajectory(trajectory)
        point = s.model.trajectory_encoder(tau[None])  # (1, D)
        return point[0], s.familiarity(tau[None], s.model.trajectory_decoder(point), point)[0]

    def encode_feedback(self, s: Served, text: str) -> Feedback:
        return self.feedback(s, text)

    def requested(self, s: Served, text: str, ask: Ask | None = None, *, strict: bool = False) -> Feedback:
        """A request's feedback: its text, or the structured ask it sent instead (never both). ``strict``
        refuses a text that was not read exactly (every word from the grammar's or the rules' own tables)
        nor with high confidence (``STRICT_CONFIDENCE``)."""
        if ask is not None:
            if text:
                raise InvalidInput("the request sets both feedback text and a structured ask; send one")
            if ask.sized:
                s.reader.check_reach(ask, f"ask ({ask.dx:g}, {ask.dy:g})")
            return s.feedback_of_ask(ask)
        fb = self.feedback(s, text)
        r = fb.reading
        # strict takes an exact reading, or the encoder's at high confidence; never words passed over or guessed
        if strict and r is not None and not r.exact and not (r.path == "encoder" and r.confidence >= STRICT_CONFIDENCE):
            raise InvalidInput(
                f"strict reading refuses {text!r}: read as {fb.text!r} by the {r.path} at confidence "
                f"{r.confidence:.2f} (strict needs every word read exactly or confidence >= {STRICT_CONFIDENCE}); "
                f"did you mean {fb.text!r}? Say it in the grammar's words or send a structured ask")
        return fb

    def adjust(self, s: Served, trajectory: np.ndarray, text: str, *, decoding: str = "anchored",
               verify: bool = False, record: bool = False, alive: Alive | None = None, ask: Ask | None = None,
               strict: bool = False, aim: float = 1.0, open_loop: bool = False) -> Adjusted:
        """``aim``: a sized ask's realization stops early only within this fraction of its tolerance.
        ``open_loop``: a verified unsized ask keeps its first decoding even when the verification fails it
        (else it is corrected in execution: nudge.realization.correct)."""
        tau = s.trajectory(trajectory)
        fb = self.requested(s, text, ask, strict=strict)
        if fb.ask is not None and fb.ask.sized and self.verify_fn is not None:
            before = s.model.trajectory_encoder(tau[None])  # (1, D)
            out = self._realize(s, tau, before, fb, decoding, verify, alive, aim)
        else:
            before, adjusted, familiarity = s.adjusted(tau[None], fb.vector[None], decoding, [fb.label], [fb.lam])
            out = Adjusted(s.domain.name, fb, adjusted[0], before[0], before[0] + fb.vector, familiarity[0],
                           decoding)
            if verify:
                check_alive(alive)
                out.verification = self._verify(s, tau, out.trajectory, fb.label, fb.lam, observe=False)
                if not (open_loop or out.verification.passed):
                    out = self._correct(s, tau, before, fb, decoding, alive, out)
                if out.realization is None:  # a corrected answer's verification is counted by the loop's
                    self._observe(s, out.verification)
        if self._recording(record, alive):
            out.recording = self._record_adjust(s, tau, out)
        return out

    def describe(self, s: Served, before: np.ndarray, after: np.ndarray, *, record: bool = False,
                 alive: Alive | None = None) -> Described:
        pair = np.stack([s.trajectory(before, "before"), s.trajectory(after, "after")])  # (2, T, S)
        points = s.model.trajectory_encoder(pair)  # (2, D)
        recon = s.model.trajectory_decoder(points)
        familiarity = s.familiarity(pair, recon, points)
        probs = s.model.feedback_decoder(points[1:] - points[:1])[0]  # (V,)
        familiarity = [f[0] for f in s.predict_describe(familiarity[:1], familiarity[1:], probs[None], pair[:1],
                                                        pair[1:], recon[:1], recon[1:])]
        vocab = s.domain.vocab
        label = tuple(int(k) for k in vocab.argmax(probs)[0])
        distributions = {g.name: probs[sl] for g, sl in zip(vocab.groups, vocab.slices)}
        confidence = math.prod(float(probs[sl][k]) for sl, k in zip(vocab.slices, label))
        out = Described(s.domain.name, s.by_label[label], distributions, confidence, points[0], points[1],
                        *familiarity)
        out.change, out.sized_text = measured(s.domain, pair[0], pair[1])
        if self._recording(record, alive):
            out.recording = self._record_describe(s, pair[0], pair[1], out)
        return out

    def extrapolate(self, s: Served, trajectory: np.ndarray, text: str, *, lambdas=None, lambda_range=None,
                    decoding: str = "anchored", verify: bool = False, record: bool = False,
                    alive: Alive | None = None, ask: Ask | None = None, strict: bool = False) -> Extrapolated:
        tau = s.trajectory(trajectory)
        fb = self.requested(s, text, ask, strict=strict)
        lam = self.resolve_lambdas(lambdas, lambda_range)
        before = s.model.trajectory_encoder(tau[None])  # (1, D)
        points = (before + lam[:, None].astype(np.float32) * fb.vector).astype(np.float32)  # (n, D)
        trajectories, familiarity = s.decode(tau, before, points, decoding)  # (n, T, S)
        out = Extrapolated(s.domain.name, fb, lam, trajectories, points, s.domain.final_position(trajectories),
                           [], before[0], familiarity, decoding)
        if verify:
            # the text's own size composes with each λ: "a bit to the left" at λ = 2 asks for 2 x 0.5
            # a sized ask at λ asks for λ times its change ("2 cm right" at λ 3: 6 cm right)
            asked = None if fb.ask is None or not fb.ask.sized else [
                float(v) * fb.ask.plane(s.domain.display_scale) for v in lam]
            out.verifications = self._verify_all(s, tau, trajectories, [fb.label] * len(lam),
                                                 [float(v) * fb.lam for v in lam], alive, asked)
        if self._recording(record, alive):
            out.recording = self._record_extrapolate(s, tau, out)
        return out

    # --- what the single and the batched calls share ----------------------------------------------

    def feedback(self, s: Served, text: str) -> Feedback:
        """The parsed text, length-checked first: nothing longer reaches the parser or the cache."""
        limit = self.limits.max_feedback_chars
        if len(text) > limit:
            raise InvalidInput(f"feedback text has {len(text)} characters; at most {limit} (this server's "
                               f"--max-feedback-chars), e.g. {s.domain.examples[0]!r}")
        return s.feedback(text)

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

    def _realize(self, s: Served, tau: np.ndarray, before: np.ndarray, fb: Feedback, decoding: str, verify: bool,
                 alive: Alive | None, aim: float = 1.0) -> Adjusted:
        """A sized ask met in execution (nudge.realization); its last execution is the verification's."""
        if decoding not in DECODINGS:
            raise InvalidInput(f"decoding {decoding!r} is not one of {DECODINGS}")
        r = realize(s, tau, before, fb.ask, decoding=decoding,
                    limits=LoopLimits(max_abs_lambda=self.limits.max_abs_lambda, aim=aim),
                    checkpoint=lambda: check_alive(alive))
        return self._realized(s, tau, before, fb, decoding, verify, r)

    def _correct(self, s: Served, tau: np.ndarray, before: np.ndarray, fb: Feedback, decoding: str,
                 alive: Alive | None, first: Adjusted) -> Adjusted:
        """An unsized ask whose first decoding ``first`` failed verification, corrected in execution
        (nudge.realization.correct); a "stay", or a feedback without an ask, keeps its first decoding."""
        stay = s.domain.label_of_displacement(np.zeros(2))
        if fb.ask is None or fb.label == stay or not fb.ask.length:
            return first
        r = correct(s, tau, before, fb.ask, fb.label, fb.lam, first.verification.summary, decoding=decoding,
                    limits=LoopLimits(max_abs_lambda=self.limits.max_abs_lambda, iterations=CORRECTION_ITERATIONS,
                                      seconds=self.limits.correction_seconds),
                    checkpoint=lambda: check_alive(alive))
        return self._realized(s, tau, before, fb, decoding, True, r, scale=fb.lam)

    def _realized(self, s: Served, tau: np.ndarray, before: np.ndarray, fb: Feedback, decoding: str, verify: bool,
                  r, scale: float | None = None) -> Adjusted:
        """The loop's answer (nudge.realization.Realized) as an Adjust's: its familiarity, P(failure), λ and
        verification (of the loop's last execution; ``scale``: an unsized ask's λ, judged by the unsized rule)."""
        familiarity = s.familiarity(tau[None], r.recon[None], before)[0]
        # the answer's failure predicted as for an unsized Adjust: one more decoder call, for D_tau(z + v)
        point = np.asarray(r.point, np.float32)[None]
        familiarity = s.predict_adjust([familiarity], tau[None], before, point, s.model.trajectory_decoder(point),
                                       r.trajectory[None], [fb.label], [1.0 if scale is None else scale])[0]
        # a sized ask's λ is the offset's; a corrected unsized one keeps the λ it was read at (the offset's
        # parts are in its realization)
        lam = fb.lam if scale is not None else \
            float(np.linalg.norm(r.vector)) / max(float(np.linalg.norm(s.by_label[fb.label].vector)), 1e-12)
        moved = Feedback(fb.label, fb.text, fb.words, r.vector, fb.reading, lam, fb.ask)
        out = Adjusted(s.domain.name, moved, r.trajectory, before[0], r.point, familiarity, decoding,
                       realization=r.realization)
        if verify:
            if scale is None:
                out.verification = judge_execution(s.domain, tau, r.trajectory, fb.label, 1.0, r.execution,
                                                   asked=r.realization.asked, limit=r.realization.limit)
            else:
                out.verification = judge_execution(s.domain, tau, r.trajectory, fb.label, scale, r.execution)
            self._observe(s, out.verification)
        return out

    def _verify(self, s: Served, original, decoded, label, scale: float, observe: bool = True):
        if self.verify_fn is None:
            raise NudgeError("verification is not available on this server")
        v = self.verify_fn(s.domain, original, decoded, label, scale=scale)
        if observe:
            self._observe(s, v)
        return v

    def _observe(self, s: Served, v: Verification) -> None:
        if self.observer is not None:
            self.observer.verified(s.domain.name, bool(v.passed))

    def _verify_all(self, s: Served, originals, decoded: np.ndarray, labels: list, scales: list[float],
                    alive: Alive | None, asked: list | None = None, observe: bool = True) -> list[Verification]:
        """Verify each of (n, T, S) ``decoded`` (``originals``: (n, T, S) or one (T, S)), against its label and
        scale or its sized ask (``asked``, plane units): all at once when the server can (``verify_many``),
        else one by one, asking ``alive`` in between."""
        if self.verify_many_fn is None or self.verify_fn is None:
            out = []
            for i in range(len(decoded)):
                check_alive(alive)
                o = originals if np.ndim(originals) == 2 else originals[i]
                if asked is not None and self.verify_fn is not None:
                    out.append(judge_execution(s.domain, o, decoded[i], labels[i], scales[i],
                                               s.domain.execute(decoded[i]), asked=asked[i]))
                else:
                    out.append(self._verify(s, o, decoded[i], labels[i], scales[i], observe=False))
        else:
            out = self.verify_many_fn(s.domain, originals, decoded, labels, scales, lambda: check_alive(alive),
                                      asked=asked)
        if observe:
            for v in out:
                self._observe(s, v)
        return out

    def _record_adjust(self, s: Served, tau: np.ndarray, out: Adjusted) -> str:
        v, fb, r = out.verification, out.feedback, out.realization
        text, summary = fb.text, "" if v is None else v.summary
        if r is not None:  # a sized ask: draw and say what was asked; either kind: how the loop met it
            d = s.domain
            if not r.corrected:
                text = f"{render(Ask(*(r.asked * d.display_scale).tolist(), sized=True), d.display_unit, whole=d.sized_moves)}"
            summary = f"{r.summary}; {summary}" if summary else r.summary
        return recording_name(self.recorder.adjust(
            domain=s.domain, original=tau, adjusted=out.trajectory, realized=None if v is None else v.realized,
            point_before=out.point_before, point_after=out.point_after, feedback_vector=fb.vector,
            feedback_text=text, words=fb.words, summary=summary,
            asked=None if r is None else r.asked, actions=None if v is None else v.actions))

    def _record_describe(self, s: Served, before: np.ndarray, after: np.ndarray, out: Described) -> str:
        return recording_name(self.recorder.describe(
            domain=s.domain, before=before, after=after, point_before=out.point_before,
            point_after=out.point_after, text=f"{out.feedback.text} (measured: {out.sized_text})",
            distributions=out.distributions,
            confidence=out.confidence))

    def _record_extrapolate(self, s: Served, tau: np.ndarray, out: Extrapolated) -> str:
        fb = out.feedback
        realized = np.stack([v.realized for v in out.verifications]) if out.verifications else None
        return recording_name(self.recorder.extrapolate(
            domain=s.domain, original=tau, lambdas=out.lambdas, trajectories=out.trajectories, realized=realized,
            points=out.points, point_before=out.point_before, feedback_vector=fb.vector, feedback_text=fb.text,
            words=fb.words, actions=[v.actions for v in out.verifications] if out.verifications else None))

    def _recording(self, asked: bool, alive: Alive | None) -> bool:
        """Whether this call writes a recording (asked for, or --record-all); when it does, the call must still
        be alive (:class:`CallEnded` otherwise)."""
        if not (asked or self.record_all):
            return False
        if not (self.allow_recording or self.record_all):
            raise NudgeError("this server does not record on request (started with --no-allow-recording); "
                             "send the call without `record`")
        if self.recorder is None:
            raise NudgeError("recording was asked for but this server has no recordings directory")
        check_alive(alive)
        return True


def recording_name(path) -> str:
    """A written file's name relative to the recordings directory: answers never reveal server paths."""
    return str(path).rsplit("/", 1)[-1]


def check_alive(alive: Alive | None) -> None:
    if alive is not None and not alive():
        raise CallEnded()
