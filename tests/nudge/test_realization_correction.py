"""The correction of an unsized ask in execution (nudge.realization.correct), on a stand-in model whose
geometry is known: a point z is the fingertip's final target (m), D_tau(z) the minimum-jerk joint path from
a fixed start to its inverse kinematics, and every feedback vector turned 60° from its word's direction, so
that the first decoding of every word misses the 45° cone. The verdicts are computed here by hand, from the
executed final fingertip positions (forward kinematics written out), never by the judging code."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from nudge.asks import Ask, nominal
from nudge.domains import get_domain
from nudge.domains.reacher.sim import inverse_kinematics, minimum_jerk
from nudge.realization import CORRECTION_ITERATIONS, LoopLimits, correct, realize

D = get_domain("reacher")
L = D.layout
Q = [L.column("theta1"), L.column("theta2")]
START = np.array([0.4, 1.3])
LIMITS = LoopLimits(iterations=16, seconds=math.inf)


def tip(states) -> np.ndarray:
    """Forward kinematics of the last state by hand: links of 0.1 and 0.11 m."""
    a, b = float(states[-1, Q[0]]), float(states[-1, Q[1]])
    return np.array([0.1 * math.cos(a) + 0.11 * math.cos(a + b), 0.1 * math.sin(a) + 0.11 * math.sin(a + b)])


def turned(v, degrees: float) -> np.ndarray:
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


class StandIn:
    """The loop's view of a model (nudge.realization.Served) with known geometry; ``jolt`` adds a rate
    spike to every decoded plan that no tracker follows."""

    def __init__(self, turn_deg: float, jolt: bool = False):
        self.domain, self.jolt = D, jolt
        self.model = SimpleNamespace(trajectory_decoder=self.decode, trajectory_encoder=self.encode)
        self.by_label = {label: SimpleNamespace(vector=turned(D.direction_of(label), turn_deg).astype(np.float32))
                         for label in D.all_labels()}

    def decode(self, points: np.ndarray) -> np.ndarray:
        out = []
        for z in np.asarray(points, np.float64):
            path = minimum_jerk(START, np.zeros(2), inverse_kinematics(z, START), steps=30)
            if self.jolt:
                path[20:24, L.column("theta2_dot")] += 40.0
            out.append(path)
        return np.asarray(out, np.float32)

    def encode(self, trajectories: np.ndarray) -> np.ndarray:
        """A behaviour's point is where its fingertip ends."""
        return np.asarray([tip(t) for t in trajectories], np.float32)


def start_behaviour(model: StandIn) -> tuple[np.ndarray, np.ndarray]:
    """tau = D_tau(z0) for z0 its own final fingertip: anchoring then adds D(z0 + v) - D(z0) to it."""
    z0 = tip(minimum_jerk(START, np.zeros(2), START + np.array([0.3, -0.4]), steps=30))
    return model.decode(z0[None])[0], z0.astype(np.float32)


def by_hand(tau, realized, word) -> tuple[float, float]:
    """(angle in degrees between the realized change and the word's direction, its component along it)."""
    change = tip(realized) - tip(tau)
    want = np.asarray(D.direction_of(word), np.float64)
    want = want / np.linalg.norm(want)
    along = float(change @ want)
    return math.degrees(math.acos(max(-1.0, min(1.0, along / max(np.linalg.norm(change), 1e-12))))), along


WORDS = ["reach higher", "move left", "move down and to the right"]


@pytest.mark.parametrize("text", WORDS)
def test_a_word_the_decoder_turns_60_degrees_is_corrected_within_the_cone(text):
    model = StandIn(60.0)
    tau, z0 = start_behaviour(model)
    word = next(label for label in D.all_labels() if D.render(label) == text)
    first = model.decode((z0 + model.by_label[word].vector)[None])[0]
    first_angle, _ = by_hand(tau, D.execute(first).states, word)
    assert first_angle > 45.0  # the premise: the first decoding misses the cone
    r = correct(model, tau, z0[None], nominal(D, word), word, 1.0, "first failed",
                decoding="anchored", limits=LIMITS)
    angle, along = by_hand(tau, r.execution.states, word)
    assert angle <= 45.0 and along >= 0.35 * 0.05, (angle, along)
    assert r.realization.met and r.realization.corrected and r.realization.first == "first failed"
    assert not r.realization.reprojected  # found from the caller's own point
    assert r.execution.rmse <= D.tracking_rmse_max
    # the answer is the anchored decoding of the point found, from the caller's own first state
    np.testing.assert_array_equal(r.trajectory[0], tau[0])
    assert np.allclose(r.point, z0 + r.vector)


def test_a_plan_no_tracker_follows_is_answered_with_the_states_it_reached():
    model = StandIn(0.0, jolt=True)
    tau, z0 = start_behaviour(model)  # the caller's behaviour has the jolt too, and so every anchored answer
    word = next(label for label in D.all_labels() if D.render(label) == "reach higher")
    plan = model.decode((z0 + model.by_label[word].vector)[None])[0]
    assert D.execute(plan).rmse > D.tracking_rmse_max  # the premise: the jolt is not followed
    r = correct(model, tau, z0[None], nominal(D, word), word, 1.0, "untracked",
                decoding="anchored", limits=LIMITS)
    again = D.execute(r.trajectory)  # the answer, executed once more: followed, and the move asked for
    assert again.rmse <= D.tracking_rmse_max
    angle, along = by_hand(tau, again.states, word)
    assert angle <= 45.0 and along >= 0.35 * 0.05
    assert r.realization.met


GAIN_OFF = 0.02
"""The numb stand-in's response to an offset at a point off its manifold (w != 0)."""


class Numb:
    """A decoder that barely responds far from its data. A point is (x, y, w): on the manifold (w = 0)
    D_tau(z) is the minimum-jerk path to the IK of (x, y); off it, the path to c + GAIN_OFF ((x, y) - c), c the
    caller's own fingertip, so that an offset of λ moves the end by GAIN_OFF λ |v| at most. E_tau of any path
    is (its final fingertip, 0): on the manifold. The caller's behaviour is encoded at (c, 1), off it (as an
    unfamiliar behaviour's point would be), and D_tau there is its own path."""

    def __init__(self, centre: np.ndarray):
        self.domain, self.centre = D, np.asarray(centre, np.float64)
        self.model = SimpleNamespace(trajectory_decoder=self.decode, trajectory_encoder=self.encode)
        self.by_label = {label: SimpleNamespace(vector=np.append(D.direction_of(label), 0.0).astype(np.float32))
                         for label in D.all_labels()}

    def decode(self, points: np.ndarray) -> np.ndarray:
        out = []
        for x, y, w in np.asarray(points, np.float64):
            end = np.array([x, y]) if abs(w) < 1e-6 else self.centre + GAIN_OFF * (np.array([x, y]) - self.centre)
            out.append(minimum_jerk(START, np.zeros(2), inverse_kinematics(end, START), steps=30))
        return np.asarray(out, np.float32)

    def encode(self, trajectories: np.ndarray) -> np.ndarray:
        return np.asarray([np.append(tip(t), 0.0) for t in trajectories], np.float32)


def numb_behaviour() -> tuple[Numb, np.ndarray, np.ndarray]:
    centre = tip(minimum_jerk(START, np.zeros(2), START + np.array([0.3, -0.4]), steps=30))
    model = Numb(centre)
    z0 = np.append(centre, 1.0).astype(np.float32)
    return model, model.decode(z0[None])[0], z0


def test_an_ask_the_decoder_cannot_move_at_the_callers_point_is_found_from_its_reconstructions_point():
    model, tau, z0 = numb_behaviour()
    word = next(label for label in D.all_labels() if D.render(label) == "reach higher")
    far = D.execute(model.decode((z0 + 10.0 * model.by_label[word].vector)[None])[0])
    _, along = by_hand(tau, far.states, word)
    assert along < 0.35 * 0.05  # the premise: even λ = 10 from z0 moves less than the least move
    r = correct(model, tau, z0[None], nominal(D, word), word, 1.0, "numb", decoding="anchored", limits=LIMITS)
    angle, along = by_hand(tau, r.execution.states, word)
    assert angle <= 45.0 and along >= 0.35 * 0.05, (angle, along)
    assert r.realization.met and r.realization.reprojected
    # both searches are counted: the first ran out its iterations
    assert r.realization.iterations > CORRECTION_ITERATIONS // 2
    assert "reconstruction" in r.realization.summary
    # the answer's point is the reconstruction's point plus the offset; familiarity reads D_tau(z0)
    projected = np.append(tip(tau), 0.0)
    np.testing.assert_allclose(r.point, projected + r.vector, atol=1e-6)
    np.testing.assert_array_equal(r.recon, tau)
    np.testing.assert_array_equal(r.trajectory[0], tau[0])


def test_a_sized_ask_is_searched_again_from_the_reconstructions_point():
    model, tau, z0 = numb_behaviour()
    ask = Ask(-2.0, 0.0, sized=True)  # 2 cm to the left
    r = realize(model, tau, z0[None], ask, decoding="anchored", limits=LoopLimits(seconds=math.inf))
    change = tip(r.execution.states) - tip(tau)
    assert np.linalg.norm(change - np.array([-0.02, 0.0])) <= 0.005, change
    assert r.realization.met and r.realization.reprojected and not r.realization.corrected


def test_an_ask_beyond_the_reach_is_not_searched_again():
    model, tau, z0 = numb_behaviour()
    ask = Ask(40.0, 0.0, sized=True)  # 40 cm right: beyond the arm's reach from any start
    r = realize(model, tau, z0[None], ask, decoding="anchored", limits=LoopLimits(seconds=math.inf))
    assert r.realization.limit and not r.realization.met and not r.realization.reprojected
    assert r.realization.iterations <= LoopLimits().iterations
