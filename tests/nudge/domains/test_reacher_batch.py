"""The batch tracker (nudge.domains.reacher.batch) gives what sim.track gives, item by item: the
same controller and MuJoCo's dynamics, within 1e-6 on states, actions, RMSE and the final fingertip."""

from __future__ import annotations

import numpy as np

from nudge.domains import REACHER
from nudge.domains.base import IDENTIFIED_DYNAMICS, MUJOCO
from nudge.domains.reacher import batch as reacher_batch
from nudge.domains.reacher import sim as rs
from nudge.domains.reacher.batch import MIN_BATCH, BatchTracker
from tools.reacher_trajectories import PAST_THE_LIMIT, SATURATING, desired_set


def test_batch_matches_track_item_by_item(monkeypatch):
    # the numpy loop itself, which the C kernel would otherwise take over for batches this small
    monkeypatch.setattr(reacher_batch, "MIN_BATCH_COMPILED", MIN_BATCH)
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
    assert np.abs(got[SATURATING].actions).max() == 1.0  # the saturating item did saturate
    # the numpy loop ran every item but the one past the joint limit, which MuJoCo stepped
    assert [g.executed_by for g in got] == [MUJOCO if i == PAST_THE_LIMIT else IDENTIFIED_DYNAMICS
                                            for i in range(len(got))]


def test_small_batches_and_execute_many():
    desired = desired_set(3, seed=1)
    sim = rs.ReacherSim()
    for g, x in zip(BatchTracker().track_many(desired), desired):
        assert np.abs(g.states - rs.track(sim, x).states).max() <= 1e-6
    many = REACHER.execute_many(desired_set(MIN_BATCH, seed=2))
    one = REACHER.execute(desired_set(MIN_BATCH, seed=2)[5])
    assert np.abs(many[5].states - one.states).max() <= 1e-6 and abs(many[5].rmse - one.rmse) <= 1e-6
