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

Pure: numpy, onnxruntime through the served model, and the domain's own execution; no gRPC.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

import numpy as np

from nudge.anchoring import anchor
from nudge.asks import Ask, decompose, feedback_steps, render
from nudge.domains.base import Execution
from nudge.judging import AskJudgement, boundary, judge_ask, reachable_along

if TYPE_CHECKING:
    from service.engine import Served

ITERATIONS = 8
"""Most iterations of the loop, each one decoder call and one batched execution: the first candidate alone,
then its two probes, then each Newton step's candidate with its probes."""
SECONDS = 0.05
"""Most wall-clock seconds the loop may take; the best candidate so far answers after it."""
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


@dataclass
class Realized:
    # (T, S) the answer's trajectory, decoded and anchored as asked
    trajectory: np.ndarray
    # its execution (the verification judges it without running it again)
    execution: Execution
    # (D,) E_tau(tau) + the offset
    point: np.ndarray
    # (D,) the offset itself
    vector: np.ndarray
    realization: Realization
    # (T, S) D_tau(z): the reconstruction the anchoring used (familiarity reads it too)
    recon: np.ndarray


def realize(s: Served, tau: np.ndarray, before: np.ndarray, ask: Ask, *, decoding: str,
            limits: LoopLimits = LoopLimits(), checkpoint: Callable[[], None] | None = None) -> Realized:
    """Meet the sized ``ask`` from ``tau`` (T, S), whose point is ``before`` (1, D); see the module docstring.
    The first candidate is decoded with D_tau(z) in one decoder call, and executed alone: most asks are met by
    it, so a met ask costs what an unsized verified Adjust does."""
    d = s.domain
    t0 = time.perf_counter()
    asked = ask.plane(d.display_scale)
    start = d.reference_final(tau)
    fraction = reachable_along(d, start, asked)
    goal, limit = asked, ""
    if fraction < 1.0:
        closest = fraction * asked
        if d.sized_moves:  # whole cells inside the walls
            closest = np.trunc(closest * d.display_scale) / d.display_scale
        limit = (f"beyond the {boundary(d)}: at most "
                 f"{render(Ask(*(closest * d.display_scale).tolist(), sized=True), d.display_unit, whole=d.sized_moves)} "
                 f"from this start")
        goal = closest if d.sized_moves else closest * EDGE_MARGIN
    else:
        closest = asked
    loop = _grid_loop if d.sized_moves else _blend_loop
    decoder = _Decoder(s, tau, before[0], decoding)
    best, iterations = loop(s, tau, before[0], decoder, goal, limits, checkpoint, t0)
    trajectory, execution, point, vector, parts = best
    realized = execution.final - start
    j = judge_ask(d, realized, asked)
    met = j.ok and not limit
    seconds = time.perf_counter() - t0
    shown = lambda v: render(Ask(*(np.asarray(v) * d.display_scale).tolist(), sized=True), d.display_unit,  # noqa: E731
                             whole=d.sized_moves)
    summary = (f"asked {shown(asked)}, realized {shown(realized)} "
               f"({'within' if j.ok else 'outside'} tolerance) in {iterations} iteration{'s' * (iterations != 1)}")
    if limit:
        summary += f"; {limit}"
    return Realized(trajectory, execution, point, vector,
                    Realization(met, iterations, seconds, parts, asked, realized, closest, limit, j, summary),
                    decoder.recon)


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


def _blend_loop(s: Served, tau, z, decode: _Decoder, goal, limits: LoopLimits, checkpoint, t0):
    d = s.domain
    if not goal.any():  # a sized "stay": the stay label's own vector, judged against no change
        stay = d.label_of_displacement(np.zeros(2))
        vector = s.by_label[stay].vector.astype(np.float32)
        decoded = decode((z + vector)[None])
        return (decoded[0], d.execute_many(decoded)[0], z + vector, vector, ((stay, 1.0),)), 1
    start = d.reference_final(tau)
    la, lb, lam = _bracket(d, goal)
    basis = np.stack([s.by_label[la].vector, s.by_label[lb].vector]).astype(np.float64)  # (2, D)
    probes = np.array([[0.0, 0.0], [PROBE, 0.0], [0.0, PROBE]])
    best, best_score, iterations = None, math.inf, 0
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
        j = judge_ask(d, changes[0], goal)
        score = _score(j)
        if score < best_score:
            parts = tuple((label, float(v)) for label, v in ((la, lam[0]), (lb, lam[1])) if abs(v) > 1e-9)
            best, best_score = (decoded[0], ex[0], points[0], vectors[0], parts), score
        if (j.ok and score <= limits.aim) or time.perf_counter() - t0 > limits.seconds:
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
    return best, iterations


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


def _grid_loop(s: Served, tau, z, decode: _Decoder, goal, limits: LoopLimits, checkpoint, t0):
    d = s.domain
    start = d.reference_final(tau)
    scale = d.display_scale
    want = np.rint(goal * scale)
    cells = want.copy()
    best, best_miss, iterations, tried = None, math.inf, 0, set()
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
        got = np.rint((ex.final - start) * scale)
        miss = float(np.abs(got - want).sum())
        if miss < best_miss:
            best, best_miss = (decoded[0], ex, point, vector, ((label, 1.0),)), miss
        if miss == 0 or time.perf_counter() - t0 > limits.seconds:
            break
        cells = cells + (want - got)
        if d.label_of_displacement(cells / scale) in tried:
            break
    return best, iterations


STEP_SAMPLE = 64
"""Training behaviours the one-step sizes are measured on at start (one decoder call on 9 x 64 points)."""


def step_sizes(s: Served) -> list[tuple[str, float, float]]:
    """Each feedback direction's one-step size in display units: (label text, nominal, decoded median),
    the nominal from the data (``Domain.direction_of``) and the decoded one measured on up to
    ``STEP_SAMPLE`` of the model's training points (their familiarity reference): the final position of
    D_tau(z + E_l(label)) against D_tau(z). Decoded, not executed: it tells a caller what an unsized step
    roughly makes; sized asks are realized to tolerance."""
    d = s.domain
    steps = feedback_steps(d)
    if d.sized_moves:  # a grid's unit step is one cell in each direction
        steps = [(d.label_of_displacement(np.array(v) / d.display_scale), None, None)
                 for v in ((1, 0), (0, 1), (-1, 0), (0, -1))]
    points = np.asarray(s.model.familiarity.points, np.float32)[:STEP_SAMPLE]
    labels = [label for label, _, _ in steps]
    if not len(points):
        return [(d.render(label), float(np.linalg.norm(d.direction_of(label))) * d.display_scale, float("nan"))
                for label in labels]
    vectors = np.stack([s.by_label[label].vector for label in labels])  # (k, D)
    moved = (points[None] + vectors[:, None]).reshape(-1, points.shape[1])
    decoded = s.model.trajectory_decoder(np.concatenate([points, moved]).astype(np.float32))
    finals = d.final_position(decoded)  # (n + k n, 2)
    base, after = finals[:len(points)], finals[len(points):].reshape(len(labels), len(points), 2)
    out = []
    for label, a in zip(labels, after):
        median = float(np.median(np.linalg.norm(a - base, axis=1))) * d.display_scale
        out.append((d.render(label), float(np.linalg.norm(d.direction_of(label))) * d.display_scale, median))
    return out
