"""Closed-loop realization: a sized ask met in execution, not only in the decoder.

The decoder's step along a feedback vector is not the data's 5 cm: it differs by direction (about 4 cm
left, 5.5 cm on a diagonal) and by start, and it saturates near the edge of the workspace. So a sized ask
("2 cm to the right") searches the feedback offset with execution in the loop:

* **reacher**: the offset is λ_a E_l(a) + λ_b E_l(b) along the two feedback directions that bracket the
  ask's angle (a direction between two words is a blend of both). It starts from the labels' nominal
  steps (:func:`nudge.asks.decompose`) and takes Newton steps on the realized change, whose 2x2 Jacobian
  in (λ_a, λ_b) is measured each iteration by two probes decoded and executed in the same batch as the
  candidate (one decoder call, one batched execution per iteration).
* **nav2d**: the offset is one label's vector; when the walk ends elsewhere, the label moves by the
  cells it missed.

It stops when the realized change is within tolerance of the ask (:func:`nudge.judging.judge_ask`), after
``LoopLimits.iterations`` iterations, or past ``LoopLimits.seconds``; the best candidate seen is the
answer either way, and :class:`Realization` says how it went. An ask beyond the workspace (the arm's
reach, the grid's walls) is realized as far as the workspace allows along it and reported as not met,
naming the most that start allows.

An **unsized** ask ("reach higher") is answered by the decoder alone, D_tau(z + v); only when that first
decoding fails its verification does the same loop correct it (:func:`correct`): it aims at the ask's
nominal step (``Ask.dx, dy``) and stops at the first candidate the verification passes (the unsized rule,
:func:`nudge.judging.judge`, and the tracking bound). On behaviour unlike the training data the decoder's
step may turn far off its word or fall short; in execution the loop still finds the move asked for. When
Newton from the word's own directions has not found it in half the iterations, every feedback direction
is tried at once at ``SCAN_STEPS`` (one decoder call, one batched execution) and Newton starts again from
the best of them: far from the data a word's vector may move the arm another word's way.

When the whole search from the behaviour's own point z = E_tau(tau) fails, it runs once more from
z' = E_tau(D_tau(z)), the point of the behaviour's reconstruction (the loop's first decoder call already
made it): far from the training data the decoder may barely respond to an offset at z, while z' lies where
the decoder was trained, and anchoring still adds the change it decodes there to the caller's own
behaviour. That answer is returned only when it passes (``Realization.reprojected``); a sized ask beyond
the workspace, never met, is not searched again.

A candidate whose plan the tracker cannot follow (RMSE over the domain's bound: a path that asks for more
than the motors give, or pushes into the elbow's joint limit) is replaced by the states the tracker reached
when they score better. They are a motion the robot has just made, so it follows them again; they are
executed once more, so that the answer's verdict is that of its own execution.

Pure: numpy, the model's decoder (:class:`Served`) and the domain's own execution; no gRPC.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Protocol

import numpy as np

from nudge.anchoring import anchor
from nudge.asks import Ask, decompose, feedback_steps, render
from nudge.domains.base import Domain, Execution
from nudge.judging import AskJudgement, boundary, judge, judge_ask, reachable_along
from nudge.vocab import Label



class Decoders(Protocol):
    # D_tau: (n, D) float32 points -> (n, T, S) behaviours
    trajectory_decoder: Callable[[np.ndarray], np.ndarray]
    # E_tau: (n, T, S) float32 behaviours -> (n, D) points (the search again from a reconstruction's point)
    trajectory_encoder: Callable[[np.ndarray], np.ndarray]


class Served(Protocol):
    """What the loop reads of a model: the service's ``service.engine.Served`` is one, and training's
    evaluations wrap their torch networks as another, so that both run this one loop."""
    domain: Domain
    model: Decoders
    # label -> its Feedback, whose ``vector`` is E_l(label) (D,)
    by_label: Mapping[Label, Any]


ITERATIONS = 8
"""Most iterations of the loop, each one decoder call and one batched execution: the first candidate alone,
then its two probes, then each Newton step's candidate with its probes."""
CORRECTION_ITERATIONS = 16
"""Most iterations of an unsized ask's correction: its goal is a direction more than a size, which the
decoder may miss by far on behaviour unlike the training data, so Newton is given more steps (within
``CORRECTION_SECONDS``)."""
SECONDS = 0.05
"""Most wall-clock seconds the loop may take; the best candidate so far answers after it."""
CORRECTION_SECONDS = 0.2
"""Most wall-clock seconds of a correction, its two searches together: the verified answer's last chance
(without it the call answers a failing verdict), and only failed first decodings pay it. Near the elbow's
limit MuJoCo itself tracks each candidate (~1.5 ms each, 24 at once in a scan): on unseen families the
slowest corrections that passed took ~180 ms on this 2-core machine, and 50 ms cut 12 of 99 short
(``python -m tools.bench_correction --correction-seconds 0.05``; docs/scale.md)."""
PROBE = 0.25
"""λ step of the probes that measure the Jacobian (a quarter of a feedback step: large enough to rise
above the tracking noise, small enough to stay in the locally linear region)."""
MAX_STEP = 1.5
"""Largest change of λ per iteration (feedback steps): Newton's step is cut to it, so one poorly measured
Jacobian cannot throw the offset out of the region the decoder was trained on."""
EDGE_MARGIN = 0.97
"""An ask beyond the workspace is realized at this fraction of the most its start allows: the edge itself
is where the arm's reach saturates."""


@dataclass(frozen=True)
class LoopLimits:
    # most iterations
    iterations: int = ITERATIONS
    # most seconds
    seconds: float = SECONDS
    # largest |λ| of the offset (the engine's Limits.max_abs_lambda)
    max_abs_lambda: float = 10.0
    # stop early once a candidate is within this fraction of the tolerance (1: as soon as it passes); a
    # conversation aims closer, since its later turns build on this one
    aim: float = 1.0


@dataclass
class Realization:
    # the realized change is within tolerance of the ask
    met: bool
    # iterations run (each one decoder call and one batched execution)
    iterations: int
    # wall-clock seconds the loop took
    seconds: float
    # the offset found: (label, λ) terms whose E_l sum to it
    parts: tuple[tuple[tuple[int, ...], float], ...]
    # (2,) the change asked for, plane units
    asked: np.ndarray
    # (2,) the change realized by the answer, plane units
    realized: np.ndarray
    # (2,) the most of the ask the workspace allows from this start (== asked when it fits), plane units
    closest: np.ndarray
    # "" when the workspace allows the ask; else why not, for people
    limit: str
    # the judgement of the answer against the ask
    judgement: AskJudgement
    # one line for people
    summary: str
    # an unsized ask whose first decoding failed verification, corrected in execution (met: the correction
    # passes it); False for a sized ask, which is always realized in the loop
    corrected: bool = False
    # the first decoding's verification summary, when it was corrected; "" otherwise
    first: str = ""
    # the answer was found by the search from E_tau(D_tau(z)), the point of the behaviour's reconstruction,
    # after the search from z itself failed: ``parts`` then sum to point - that point, not point - z
    reprojected: bool = False


@dataclass
class Realized:
    # (T, S) the answer's trajectory, decoded and anchored as asked
    trajectory: np.ndarray
    # its execution (the verification judges it without running it again)
    execution: Execution
    # (D,) the point decoded: E_tau(tau) + the offset (reprojected: E_tau(D_tau(z)) + the offset)
    point: np.ndarray
    # (D,) the offset itself
    vector: np.ndarray
    realization: Realization
    # (T, S) D_tau(z): the reconstruction of the caller's behaviour, which familiarity reads (and the
    # anchoring used, unless reprojected)
    recon: np.ndarray


def realize(s: Served, tau: np.ndarray, before: np.ndarray, ask: Ask, *, decoding: str,
            limits: LoopLimits = LoopLimits(), checkpoint: Callable[[], None] | None = None) -> Realized:
    """Meet the sized ``ask`` from ``tau`` (T, S), whose point is ``before`` (1, D); see the module docstring.
    The first candidate is decoded with D_tau(z) in one decoder call, and executed alone: most asks are met by
    it, so a met ask costs what an unsized verified Adjust does."""
    d = s.domain
    t0 = time.perf_counter()
    asked = ask.plane(d.display_scale)
    goal, closest, limit = _within_reach(d, d.reference_final(tau), asked)

    def assess(change: np.ndarray, ex: Execution) -> tuple[float, bool]:
        if d.sized_moves:
            miss = float(np.abs(np.rint(change * d.display_scale) - np.rint(goal * d.display_scale)).sum())
            return miss, miss == 0
        j = judge_ask(d, change, goal)
        score = _score(j)
        if not d.tracked(ex):  # the verification fails it whatever its change: after every tracked one
            return 1.0 + score, False
        return score, j.ok and score <= limits.aim

    run = lambda point: _run(s, tau, point, asked, goal, closest, limit, assess, decoding, limits,  # noqa: E731
                             checkpoint, t0)
    return _reprojected(s, run(before), run, limits, t0)


def correct(s: Served, tau: np.ndarray, before: np.ndarray, ask: Ask, label: Label, scale: float, first: str, *,
            decoding: str, limits: LoopLimits = LoopLimits(), checkpoint: Callable[[], None] | None = None
            ) -> Realized:
    """Correct an unsized ``ask`` (``label`` at λ ``scale``) whose first decoding failed verification
    (``first``: that verification's summary): the loop aims at the ask's nominal step and stops at the first
    candidate the verification's own rule passes (direction, least move, tracking)."""
    d = s.domain
    t0 = time.perf_counter()
    asked = ask.plane(d.display_scale)
    goal, closest, limit = _within_reach(d, d.reference_final(tau), asked)

    def assess(change: np.ndarray, ex: Execution) -> tuple[float, bool]:
        if judge(d, change, label, scale).ok and d.tracked(ex):
            return 0.0, True
        # a candidate that fails ranks after every one that passes, by its distance from the goal
        if d.sized_moves:
            return 1.0 + float(np.abs(np.rint((change - goal) * d.display_scale)).sum()), False
        return 1.0 + _score(judge_ask(d, change, goal)) + (0.0 if d.tracked(ex) else 1.0), False

    run = lambda point: _run(s, tau, point, asked, goal, closest, limit, assess, decoding, limits,  # noqa: E731
                             checkpoint, t0, first=first)
    return _reprojected(s, run(before), run, limits, t0)


def _reprojected(s: Served, found: Realized, run: Callable[[np.ndarray], Realized], limits: LoopLimits,
                 t0: float) -> Realized:
    """``found`` (the search from z), or where it fails, the search again from E_tau(D_tau(z)) when that one
    passes (see the module docstring); the answer counts the iterations of both."""
    r = found.realization
    if r.met or (r.limit and not r.corrected) or time.perf_counter() - t0 > limits.seconds:
        return found
    again = run(np.asarray(s.model.trajectory_encoder(found.recon[None].astype(np.float32)), np.float32))
    answer, other = (again, found) if again.realization.met else (found, again)
    a = answer.realization
    a.iterations += other.realization.iterations
    a.seconds = time.perf_counter() - t0
    a.reprojected = answer is again
    a.summary = _summary(s.domain, a)
    # familiarity reads the caller's own reconstruction, whichever point the answer was found from
    return Realized(answer.trajectory, answer.execution, answer.point, answer.vector, a, found.recon)


def _within_reach(d, start: np.ndarray, asked: np.ndarray) -> tuple[np.ndarray, np.ndarray, str]:
    """-> the goal the loop aims at, the most of ``asked`` the workspace allows from ``start`` (== asked
    when it fits), and why not ("" when it does)."""
    fraction = reachable_along(d, start, asked)
    if fraction >= 1.0:
        return asked, asked, ""
    closest = fraction * asked
    if d.sized_moves:  # whole cells inside the walls
        closest = np.trunc(closest * d.display_scale) / d.display_scale
    limit = (f"beyond the {boundary(d)}: at most "
             f"{render(Ask(*(closest * d.display_scale).tolist(), sized=True), d.display_unit, whole=d.sized_moves)} "
             f"from this start")
    return (closest if d.sized_moves else closest * EDGE_MARGIN), closest, limit


def _run(s: Served, tau, before, asked, goal, closest, limit: str, assess, decoding: str, limits: LoopLimits,
         checkpoint, t0: float, first: str | None = None) -> Realized:
    d = s.domain
    start = d.reference_final(tau)
    loop = _grid_loop if d.sized_moves else _blend_loop
    decoder = _Decoder(s, tau, before[0], decoding)
    scan = first is not None and not d.sized_moves
    # a correction keeps half its iterations for a scan of every direction, should Newton from its own fail
    own = LoopLimits(limits.iterations // 2, limits.seconds, limits.max_abs_lambda, limits.aim) if scan else limits
    best, iterations, met, score = loop(s, tau, before[0], decoder, goal, assess, own, checkpoint, t0)
    if scan and not met and time.perf_counter() - t0 <= limits.seconds:
        found, more, found_met, found_score = _scan_restart(s, tau, before[0], decoder, goal, assess, limits,
                                                            checkpoint, t0, iterations)
        iterations += more
        if found_score < score:
            best, met = found, found_met
    trajectory, execution, point, vector, parts = best
    realized = execution.final - start
    j = judge_ask(d, realized, asked)
    if first is None:
        met = j.ok and not limit
    r = Realization(met, iterations, time.perf_counter() - t0, parts, asked, realized, closest, limit, j, "",
                    corrected=first is not None, first=first or "")
    r.summary = _summary(d, r)
    return Realized(trajectory, execution, point, vector, r, decoder.recon)


def _summary(d: Domain, r: Realization) -> str:
    """The realization's line for people."""
    shown = lambda v: render(Ask(*(np.asarray(v) * d.display_scale).tolist(), sized=True), d.display_unit,  # noqa: E731
                             whole=d.sized_moves)
    plural = "s" * (r.iterations != 1)
    if not r.corrected:
        summary = (f"asked {shown(r.asked)}, realized {shown(r.realized)} "
                   f"({'within' if r.judgement.ok else 'outside'} tolerance) in {r.iterations} iteration{plural}")
    else:
        summary = (f"the first decoding failed verification; corrected in execution towards {shown(r.asked)} "
                   f"(one step): realized {shown(r.realized)}, {'passed' if r.met else 'still failing'} after "
                   f"{r.iterations} iteration{plural}")
    if r.reprojected:
        summary += ", searched again from the point of the behaviour's reconstruction"
    if r.limit:
        summary += f"; {r.limit}"
    return summary


class _Decoder:
    """Decodes candidate points as the answer will be (anchored or plain); the first call also decodes
    D_tau(z), in the same batch, and keeps it for anchoring and familiarity."""

    def __init__(self, s: Served, tau: np.ndarray, z: np.ndarray, decoding: str):
        self.s, self.tau, self.z, self.decoding = s, tau, z, decoding
        self.recon: np.ndarray | None = None

    def __call__(self, points: np.ndarray) -> np.ndarray:
        first = self.recon is None
        batch = np.concatenate([self.z[None], points]) if first else points
        decoded = self.s.model.trajectory_decoder(batch.astype(np.float32))  # (n, T, S)
        if first:
            self.recon, decoded = decoded[0], decoded[1:]
        return decoded if self.decoding == "plain" else anchor(self.s.domain.layout, self.tau, self.recon, decoded)


def _score(j: AskJudgement) -> float:
    """How far a candidate is from the ask, in tolerances (<= 1 on both counts passes)."""
    angle = 0.0 if j.angle_deg is None or not j.angle_tolerance_deg else j.angle_deg / j.angle_tolerance_deg
    length = abs(j.length_error) / j.length_tolerance if j.length_tolerance else float(not j.length_ok)
    return max(length, angle)


def _blend_loop(s: Served, tau, z, decode: _Decoder, goal, assess, limits: LoopLimits, checkpoint, t0,
                bracket=None):
    """-> the best candidate (decoded, execution, point, vector, parts), the iterations run, whether
    ``assess`` (change, execution) -> (score, done) called it done, and its score. ``bracket``: the two
    labels and the λ to start from (default: those of the goal's direction, :func:`_bracket`)."""
    d = s.domain
    start = d.reference_final(tau)
    if not goal.any():  # a sized "stay": the stay label's own vector, judged against no change
        stay = d.label_of_displacement(np.zeros(2))
        vector = s.by_label[stay].vector.astype(np.float32)
        decoded = decode((z + vector)[None])
        ex = d.execute_many(decoded)[0]
        score, done = assess(ex.final - start, ex)
        return (decoded[0], ex, z + vector, vector, ((stay, 1.0),)), 1, done, score
    la, lb, lam = bracket if bracket is not None else _bracket(d, goal)
    basis = np.stack([s.by_label[la].vector, s.by_label[lb].vector]).astype(np.float64)  # (2, D)
    probes = np.array([[0.0, 0.0], [PROBE, 0.0], [0.0, PROBE]])
    best, best_score, best_done, iterations = None, math.inf, False, 0
    known = None  # the candidate already run at this λ (decoded, execution, change), when probes are still owed
    while iterations < limits.iterations:
        if checkpoint is not None:
            checkpoint()
        iterations += 1
        # the first candidate runs alone (most asks are met by it); later ones with the two probes
        offsets = probes[1:] if known is not None else probes[:1] if iterations == 1 else probes
        vectors = ((lam[None] + offsets) @ basis).astype(np.float32)  # (k, D)
        points = z[None] + vectors
        decoded = decode(points)
        ex = d.execute_many(decoded)
        changes = np.stack([e.final - start for e in ex])  # (k, 2)
        if known is not None:  # the probes of the candidate run before
            decoded, ex = np.concatenate([known[0][None], decoded]), [known[1], *ex]
            changes = np.concatenate([known[2][None], changes])
            points, vectors = np.concatenate([known[3][None], points]), np.concatenate([known[4][None], vectors])
            known = None
        score, done = assess(changes[0], ex[0])
        answer = decoded[0], ex[0]
        if not done and not d.tracked(ex[0]):
            answer, score, done = _followed(d, ex[0], start, assess, answer, score, done)
        if score < best_score:
            parts = tuple((label, float(v)) for label, v in ((la, lam[0]), (lb, lam[1])) if abs(v) > 1e-9)
            best, best_score, best_done = (*answer, points[0], vectors[0], parts), score, done
        if done or time.perf_counter() - t0 > limits.seconds:
            break
        if len(changes) == 1:  # no Jacobian yet: the next call runs the probes of this same λ
            known = (decoded[0], ex[0], changes[0], points[0], vectors[0])
            continue
        jac = (changes[1:] - changes[0]).T / PROBE  # (2, 2): d change / d λ
        step, *_ = np.linalg.lstsq(jac, goal - changes[0], rcond=1e-6)
        norm = float(np.linalg.norm(step))
        if norm > MAX_STEP:
            step *= MAX_STEP / norm
        lam = np.clip(lam + step, -limits.max_abs_lambda, limits.max_abs_lambda)
    return best, iterations, best_done, best_score


SCAN_STEPS = (0.5, 1.0, 2.0)
"""λ of every feedback direction tried at once when a correction's Newton steps from the word's own
direction fail: the decoder may move one word's way for another's on behaviour it never saw."""


def _scan_restart(s: Served, tau, z, decode: _Decoder, goal, assess, limits: LoopLimits, checkpoint, t0, used: int):
    """Every feedback direction at each of ``SCAN_STEPS``, decoded and executed in one batch; Newton again
    from the best of them (its label and the next one round), with the iterations left after ``used``."""
    d = s.domain
    start = d.reference_final(tau)
    labels = [label for label, _, _ in feedback_steps(d)]
    terms = [(label, lam) for label in labels for lam in SCAN_STEPS]
    vectors = np.stack([lam * s.by_label[label].vector for label, lam in terms]).astype(np.float32)
    decoded = decode(z[None] + vectors)
    executed = d.execute_many(decoded)
    scores = [assess(e.final - start, e) for e in executed]
    k = min(range(len(terms)), key=lambda i: scores[i][0])
    label, lam = terms[k]
    found = (decoded[k], executed[k], z + vectors[k], vectors[k], ((label, float(lam)),))
    left = limits.iterations - used - 1
    if scores[k][1] or left < 2 or time.perf_counter() - t0 > limits.seconds:
        return found, 1, scores[k][1], scores[k][0]
    nxt = labels[(labels.index(label) + 1) % len(labels)]
    again = LoopLimits(left, limits.seconds, limits.max_abs_lambda, limits.aim)
    best, n, done, score = _blend_loop(s, tau, z, decode, goal, assess, again, checkpoint, t0,
                                       bracket=(label, nxt, np.array([lam, 0.0])))
    return (best, n + 1, done, score) if score < scores[k][0] else (found, n + 1, scores[k][1], scores[k][0])


def _followed(d, ex: Execution, start: np.ndarray, assess, answer, score: float, done: bool):
    """A candidate whose plan the tracker could not follow, replaced by the states it reached when they
    score better: a motion the robot has just made, which it follows again (executed once more, so that
    the answer's verdict is its own execution's)."""
    states = np.asarray(ex.states, np.float32)
    again = d.execute_many(states[None])[0]
    f_score, f_done = assess(again.final - start, again)
    if f_score < score:
        return (states, again), f_score, f_done
    return answer, score, done


def _bracket(d, goal: np.ndarray):
    """The two feedback labels whose directions bracket ``goal`` and the nominal λ along each; an ask
    along one label's direction takes its neighbour counter-clockwise as the second (at λ 0), so that the
    loop can still correct the direction."""
    parts = decompose(d, Ask(*(goal * d.display_scale).tolist(), sized=True))
    steps = feedback_steps(d)
    labels = [label for label, _, _ in steps]
    la, lam_a = parts[0]
    if len(parts) == 2:
        (lb, lam_b) = parts[1]
    else:
        lb, lam_b = labels[(labels.index(la) + 1) % len(labels)], 0.0
    return la, lb, np.array([lam_a, lam_b], np.float64)


def _grid_loop(s: Served, tau, z, decode: _Decoder, goal, assess, limits: LoopLimits, checkpoint, t0):
    """:func:`_blend_loop` on a grid: one label's vector, moved by the cells the walk missed."""
    d = s.domain
    start = d.reference_final(tau)
    scale = d.display_scale
    want = np.rint(goal * scale)
    cells = want.copy()
    best, best_score, best_done, iterations, tried = None, math.inf, False, 0, set()
    while iterations < limits.iterations:
        if checkpoint is not None:
            checkpoint()
        iterations += 1
        label = d.label_of_displacement(cells / scale)
        tried.add(label)
        vector = s.by_label[label].vector.astype(np.float32)
        point = z + vector
        decoded = decode(point[None])
        ex = d.execute_many(decoded)[0]
        score, done = assess(ex.final - start, ex)
        if score < best_score:
            best, best_score, best_done = (decoded[0], ex, point, vector, ((label, 1.0),)), score, done
        if done or time.perf_counter() - t0 > limits.seconds:
            break
        got = np.rint((ex.final - start) * scale)
        cells = cells + (want - got)
        if d.label_of_displacement(cells / scale) in tried:
            break
    return best, iterations, best_done, best_score
