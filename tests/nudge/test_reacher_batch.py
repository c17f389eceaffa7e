"""The batch tracker (nudge.domains.reacher_batch) gives what reacher_sim.track gives, item by item: the
same controller and MuJoCo's dynamics, within 1e-6 on states, actions, RMSE and the final fingertip."""

from __future__ import annotations

import numpy as np

from nudge.domains import reacher_sim as rs
from nudge.domains.reacher import JOINT1_RANGE, REACHER
from nudge.domains.reacher_batch import MIN_BATCH, BatchTracker


def desired_set(n: int, seed: int = 0) -> np.ndarray:
    """Expert episodes, half of them perturbed (not dynamically consistent, as a decoded trajectory may be),
    one with a large jump that saturates the torque, one driven past the elbow's joint limit."""
    sim, rng = rs.ReacherSim(), np.random.default_rng(seed)
    out = []
    for i in range(n):
        theta, rate = rs.initial_state(rng)
        x = rs.expert(sim, theta, rate, rs.sample_target(rng)).states.astype(np.float64)
        if i % 2:
            x = x + rng.normal(0, 0.05, x.shape)
        out.append(x)
    if n > 3:
        out[1][20:, REACHER.layout.column("theta1")] += 2.0  # far beyond what the torque limit can follow
        out[3][:, REACHER.layout.column("theta2")] = np.linspace(0, JOINT1_RANGE + 0.2, REACHER.layout.length)
    return np.array(out, np.float32)


def test_batch_matches_track_item_by_item():
    tracker = BatchTracker()
    assert tracker.exact  # the identified dynamics fit MuJoCo's
    desired = desired_set(2 * MIN_BATCH)
    sim = rs.ReacherSim()
    got = tracker.track_many(desired)
    assert len(got) == len(desired)
    for x, g in zip(desired, got):
        ref = rs.track(sim, x)
        assert np.abs(g.states - ref.states).max() <= 1e-6
        assert np.abs(g.actions - ref.actions).max() <= 1e-6
        assert abs(g.rmse - ref.rmse) <= 1e-6
        assert np.abs(g.final_fingertip - ref.final_fingertip).max() <= 1e-6
    assert np.abs(got[1].actions).max() == 1.0  # the saturating item did saturate


def test_small_batches_and_execute_many():
    desired = desired_set(3, seed=1)
    sim = rs.ReacherSim()
    for g, x in zip(BatchTracker().track_many(desired), desired):
        assert np.array_equal(g.states, rs.track(sim, x).states)
    many = REACHER.execute_many(desired_set(MIN_BATCH, seed=2))
    one = REACHER.execute(desired_set(MIN_BATCH, seed=2)[5])
    assert np.abs(many[5].states - one.states).max() <= 1e-6 and abs(many[5].rmse - one.rmse) <= 1e-6
