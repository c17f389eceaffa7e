"""The single tracker (nudge.domains.reacher.single) gives what sim.track gives: its C loop within
1e-6 on states, actions, RMSE and the final fingertip wherever it tracks, MuJoCo itself where it gives up."""

from __future__ import annotations

import threading

import mujoco
import numpy as np
import pytest

from nudge.domains import REACHER
from nudge.domains.base import IDENTIFIED_DYNAMICS, MUJOCO
from nudge.domains.reacher import sim as rs
from nudge.domains.reacher import single as reacher_single
from nudge.domains.reacher.dynamics import ELBOW_CLEAR
from nudge.domains.reacher.single import SingleTracker
from tools.reacher_trajectories import PAST_THE_LIMIT, SATURATING, desired_set, overshooting


def assert_same(got: rs.Tracking, ref: rs.Tracking) -> None:
    assert np.abs(got.states - ref.states).max() <= 1e-6
    assert np.abs(got.actions - ref.actions).max() <= 1e-6
    assert abs(got.rmse - ref.rmse) <= 1e-6
    assert np.abs(got.final_fingertip - ref.final_fingertip).max() <= 1e-6


def test_the_kernel_is_built():
    # pyproject's extension is optional; without it every trajectory goes to MuJoCo, correct but ~25x slower
    assert reacher_single._kernel is not None, "no C compiler at install? rerun deploy/setup.sh with one"
    assert SingleTracker().compiled


def test_the_c_loop_matches_track():
    tracker, sim = SingleTracker(), rs.ReacherSim()
    desired = desired_set(64, seed=3)
    rng = np.random.default_rng(4)
    smooth = desired[::4].astype(np.float64)  # decoded-like: smooth errors rather than white noise
    smooth += 0.2 * np.sin(np.linspace(0, 3, REACHER.layout.length))[None, :, None] * rng.normal(size=(len(smooth), 1, 4))
    for i, x in enumerate([*desired, *smooth.astype(np.float32)]):
        got = tracker.track_compiled(x)
        if i == PAST_THE_LIMIT:
            assert got is None
            continue
        assert got is not None, f"item {i} went to MuJoCo"
        ref = rs.track(sim, x)
        assert_same(got, ref)
        assert_same(tracker.track(x), got)
        assert (got.executed_by, ref.executed_by) == (IDENTIFIED_DYNAMICS, MUJOCO)
    assert np.abs(tracker.track_compiled(desired[SATURATING]).actions).max() == 1.0  # the torque limit bound


def test_near_the_joint_limit_mujoco_tracks():
    tracker, sim = SingleTracker(), rs.ReacherSim()
    past, over = desired_set(4)[PAST_THE_LIMIT], overshooting()
    assert np.abs(over[:, 1]).max() < ELBOW_CLEAR < np.abs(rs.track(sim, over).states[:, 1]).max()
    for x in (past, over):
        assert tracker.track_compiled(x) is None
        ref, got = rs.track(sim, x), tracker.track(x)
        assert np.array_equal(got.states, ref.states) and got.rmse == ref.rmse
        assert got.executed_by == MUJOCO


@pytest.mark.parametrize("why", ["dynamics that do not fit", "no compiled kernel"])
def test_then_mujoco_tracks_everything(why, monkeypatch):
    model = mujoco.MjModel.from_xml_string(rs.MJCF)
    if why == "dynamics that do not fit":
        model.jnt_stiffness[model.joint("joint1").id] = 5.0
    else:
        monkeypatch.setattr(reacher_single, "_kernel", None)
    tracker, x = SingleTracker(model), desired_set(1)[0]
    assert not tracker.compiled and tracker.track_compiled(x) is None
    got = tracker.track(x)
    assert np.array_equal(got.states, rs.track(rs.ReacherSim(model), x).states) and got.executed_by == MUJOCO


def test_bad_input():
    tracker = SingleTracker()
    with pytest.raises(ValueError, match=r"expected \(51, 4\)"):
        tracker.track(np.zeros((50, 4)))
    x = desired_set(1)[0].copy()
    x[0, 2] = np.nan  # MuJoCo's own checks decide what a NaN start does
    assert tracker.track_compiled(x) is None
    with pytest.raises(ValueError, match="angles holds 8 bytes; expected 102 float64"):
        reacher_single._kernel.track(np.zeros((50, 2)), tracker.dynamics.packed, np.zeros(1),
                                     np.zeros((51, 2)), np.zeros((50, 2)), 0., 0., 0., 0., 1., 1., .01, 3., 2)


def test_threads_track_alike():
    desired = desired_set(8, seed=5)
    want = [rs.track(rs.ReacherSim(), x).states for x in desired]
    got = {}

    def run(k):
        tracker = SingleTracker()
        got[k] = [tracker.track(x).states for _ in range(3) for x in desired]

    threads = [threading.Thread(target=run, args=(k,)) for k in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for states in got.values():
        assert all(np.abs(s - want[i % len(desired)]).max() <= 1e-6 for i, s in enumerate(states))


def test_a_callers_own_simulator_tracks_through_the_c_loop_unless_noise_is_added():
    own, ref_sim = rs.ReacherSim(), rs.ReacherSim()
    desired = desired_set(8, seed=5)
    for i, x in enumerate(desired):
        got, ref = reacher_single.track(own, x), rs.track(ref_sim, x)
        assert_same(got, ref)
        assert got.executed_by == (MUJOCO if i == PAST_THE_LIMIT else IDENTIFIED_DYNAMICS)
    noise = np.random.default_rng(6).normal(scale=0.1, size=(REACHER.layout.length - 1, 2))
    got, ref = reacher_single.track(own, desired[1], noise), rs.track(ref_sim, desired[1], noise)
    assert got.executed_by == MUJOCO and np.array_equal(got.states, ref.states)
