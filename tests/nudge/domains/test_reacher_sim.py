"""The MuJoCo reacher: the model is Reacher-v5's, the expert reaches, the tracker follows, all deterministic."""

import threading

import mujoco
import numpy as np
import pytest

from nudge.domains import REACHER
from nudge.domains.reacher import sim as rs
from nudge.domains.reacher import spec as reacher

L = REACHER.layout


@pytest.fixture(scope="module")
def sim():
    return rs.ReacherSim()


def _episodes(n, seed):
    rng = np.random.default_rng(seed)
    return [(*rs.initial_state(rng), rs.sample_target(rng)) for _ in range(n)]


def test_mujoco_fingertip_matches_analytic_kinematics(sim):
    rng = np.random.default_rng(0)
    for theta in rng.uniform([-2 * np.pi, -3.0], [2 * np.pi, 3.0], size=(100, 2)):
        sim.reset(theta, [0.0, 0.0])
        np.testing.assert_allclose(sim.fingertip(), reacher.fingertip(*theta), atol=1e-9, rtol=0)
    # the target sits where reset puts it, through Reacher-v5's slide joints (ref .1, -.1)
    sim.reset([0.0, 0.0], [0.0, 0.0], target=[0.07, -0.12])
    np.testing.assert_allclose(sim.data.xpos[sim.model.body("target").id, :2], [0.07, -0.12], atol=1e-12)
    # also after stepping: the fingertip is read at the state reached, not at an RK4 stage
    sim.reset([0.3, -0.4], [2.0, -1.0])
    for _ in range(5):
        sim.step([0.7, -0.3])
    s = sim.state()
    np.testing.assert_allclose(sim.fingertip(), reacher.fingertip(s[L.column("theta1")], s[L.column("theta2")]),
                               atol=1e-9, rtol=0)


def test_model_parameters_are_reacher_v5():
    m = rs.load_model()
    assert m.opt.timestep == 0.01 and m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    assert rs.FRAME_SKIP * m.opt.timestep == pytest.approx(reacher.DT)
    np.testing.assert_allclose(m.body("body1").pos[:2], [reacher.LINK0, 0.0])
    np.testing.assert_allclose(m.body("fingertip").pos[:2], [reacher.LINK1, 0.0])
    assert not m.joint("joint0").limited[0]
    assert m.joint("joint1").limited[0]
    np.testing.assert_allclose(m.joint("joint1").range, [-3.0, 3.0])
    for j in ("joint0", "joint1"):
        assert m.dof_armature[m.joint(j).dofadr[0]] == 1.0
        assert m.dof_damping[m.joint(j).dofadr[0]] == 1.0
    for a, j in (("motor0", "joint0"), ("motor1", "joint1")):
        assert m.actuator(a).gear[0] == 200.0
        np.testing.assert_allclose(m.actuator(a).ctrlrange, [-1.0, 1.0])
        assert m.actuator(a).ctrllimited[0]
        assert m.actuator(a).trnid[0] == m.joint(j).id
    # qpos is Gymnasium's [joint0, joint1, target_x, target_y]
    assert [m.joint(n).qposadr[0] for n in ("joint0", "joint1", "target_x", "target_y")] == [0, 1, 2, 3]


def test_disabled_collisions_change_nothing():
    with_contacts = mujoco.MjModel.from_xml_string(rs.MJCF)
    with_contacts.opt.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    a, b = rs.ReacherSim(), rs.ReacherSim(with_contacts)
    for th, thd, target in _episodes(3, 5):
        ea, eb = rs.expert(a, th, thd, target), rs.expert(b, th, thd, target)
        np.testing.assert_array_equal(ea.states, eb.states)
        np.testing.assert_array_equal(ea.actions, eb.actions)


def test_initial_state_and_targets_follow_reacher_v5():
    rng = np.random.default_rng(1)
    starts = [rs.initial_state(rng) for _ in range(500)]
    assert max(np.abs(q).max() for q, _ in starts) <= 0.1
    assert max(np.abs(v).max() for _, v in starts) <= 0.005
    r = np.linalg.norm([rs.sample_target(rng) for _ in range(2000)], axis=1)
    assert r.min() >= rs.MIN_TARGET_RADIUS and r.max() <= reacher.TARGET_RADIUS
    # uniform on the annulus: the median radius splits its area in half
    assert np.median(r) == pytest.approx(np.sqrt((rs.MIN_TARGET_RADIUS ** 2 + reacher.TARGET_RADIUS ** 2) / 2), abs=0.005)


def test_inverse_kinematics_reaches_and_picks_the_nearest_solution():
    rng = np.random.default_rng(2)
    for _ in range(200):
        target, near = rs.sample_target(rng), rng.uniform(-4, 4, size=2)
        q = rs.inverse_kinematics(target, near)
        np.testing.assert_allclose(reacher.fingertip(*q), target, atol=1e-12)
        assert abs(q[1]) <= 3.0 and abs(q[0] - near[0]) <= np.pi + 1e-12
        # the other elbow solution is no closer
        other = np.array([q[0] + 2 * np.arctan2(reacher.LINK1 * np.sin(q[1]), reacher.LINK0 + reacher.LINK1 * np.cos(q[1])),
                          -q[1]])
        other[0] = near[0] + (other[0] - near[0] + np.pi) % (2 * np.pi) - np.pi
        np.testing.assert_allclose(reacher.fingertip(*other), target, atol=1e-12)
        assert np.sum((q - near) ** 2) <= np.sum((other - near) ** 2) + 1e-12
    # out of reach: as close as the arm gets, along the same bearing
    q = rs.inverse_kinematics([0.3, 0.0], [0.0, 0.0])
    np.testing.assert_allclose(reacher.fingertip(*q), [reacher.LINK0 + reacher.LINK1, 0.0], atol=1e-12)


def test_expert_reaches_its_targets(sim):
    errors = []
    for th, thd, target in _episodes(200, 3):
        ep = rs.expert(sim, th, thd, target)
        assert ep.states.shape == L.shape and ep.states.dtype == np.float32
        assert ep.actions.shape == (reacher.EPISODE_STEPS, 2) and ep.actions.dtype == np.float32
        assert np.abs(ep.actions).max() <= 1.0
        np.testing.assert_allclose(ep.states[0, [L.column("theta1"), L.column("theta2")]], th, atol=1e-6)
        final = ep.states[-1]
        np.testing.assert_allclose(reacher.fingertip(final[L.column("theta1")], final[L.column("theta2")]),
                                   ep.final_fingertip, atol=1e-6)
        errors.append(ep.reach_error)
    errors = np.array(errors)
    print(f"expert reach error over 200: median {np.median(errors) * 1e3:.3f} mm, "
          f"p95 {np.percentile(errors, 95) * 1e3:.3f} mm, max {errors.max() * 1e3:.3f} mm")
    assert np.median(errors) < 2e-4 and errors.max() < 1e-3  # metres; STEP is 0.05


def test_expert_is_smooth(sim):
    th, thd, target = _episodes(1, 4)[0]
    ep = rs.expert(sim, th, thd, target)
    # minimum jerk: acceleration changes per step by at most (60 d/T³)·DT against a peak of 5.77 d/T², a
    # ratio of 10.4·DT/T = 0.35 for T = REACH_STEPS·DT; a bang-bang torque would flip sign (ratio 2)
    ratio = 10.4 / rs.REACH_STEPS
    acc = np.diff(ep.states[:, [L.column("theta1_dot"), L.column("theta2_dot")]], axis=0) / reacher.DT
    assert np.abs(np.diff(acc, axis=0)).max() < 1.2 * ratio * np.abs(acc).max()
    assert np.abs(np.diff(ep.actions, axis=0)).max() < 1.2 * ratio * np.abs(ep.actions).max()


def test_track_reproduces_expert_and_actions_replay(sim):
    for th, thd, target in _episodes(20, 6):
        ep = rs.expert(sim, th, thd, target)
        tr = rs.track(sim, ep.states)
        assert tr.rmse < 1e-3
        np.testing.assert_allclose(tr.states, ep.states, atol=5e-3)
        assert np.abs(tr.actions).max() <= 1.0
        # an agent replaying the actions as Reacher-v5 actions gets the same states
        s0 = tr.states[0].astype(np.float64)
        sim.reset(s0[[L.column("theta1"), L.column("theta2")]], s0[[L.column("theta1_dot"), L.column("theta2_dot")]])
        replay = [sim.state()]
        for a in tr.actions:
            sim.step(a)
            replay.append(sim.state())
        np.testing.assert_allclose(np.array(replay, np.float32), tr.states, atol=1e-5)


def test_track_is_torque_limited_and_reports_poor_tracking(sim):
    desired = np.zeros(L.shape)
    desired[25:, L.column("theta1")] = 2.0  # a jump no torque-limited arm can follow
    tr = rs.track(sim, desired)
    assert np.abs(tr.actions).max() == pytest.approx(1.0)
    assert tr.rmse > 0.1


def test_deterministic_across_calls_sims_and_threads():
    th, thd, target = _episodes(1, 7)[0]
    first = rs.expert(rs.ReacherSim(), th, thd, target)
    results = [None] * 4

    def run(i):
        s = rs.ReacherSim()
        results[i] = [rs.expert(s, th, thd, target) for _ in range(10)]

    threads = [threading.Thread(target=run, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for eps in results:
        for ep in eps:
            np.testing.assert_array_equal(ep.states, first.states)
            np.testing.assert_array_equal(ep.actions, first.actions)
            assert ep.reach_error == first.reach_error


def test_track_rejects_a_wrong_shape(sim):
    with pytest.raises(ValueError, match=r"\(51, 4\)"):
        rs.track(sim, np.zeros((50, 4)))


def test_any_reacher_v5_episode_fits_the_accepted_elbow_range(sim):
    # full torque into the soft limit for a whole episode, and random actions: the layout must accept both
    worst = 0.0
    for a0 in (-1.0, 0.0, 1.0):
        for a1 in (-1.0, 1.0):
            sim.reset([0.0, 0.0], [0.0, 0.0])
            for _ in range(reacher.EPISODE_STEPS):
                sim.step([a0, a1])
                worst = max(worst, abs(sim.state()[L.column("theta2")]))
    rng = np.random.default_rng(0)
    random_worst = 0.0
    for _ in range(50):
        sim.reset(*rs.initial_state(rng))
        for _ in range(reacher.EPISODE_STEPS):
            sim.step(rng.uniform(-1, 1, size=2))
            random_worst = max(random_worst, abs(sim.state()[L.column("theta2")]))
    print(f"largest |theta2|: full torque {worst:.3f} rad, random actions {random_worst:.3f} rad")
    assert reacher.JOINT1_RANGE < worst <= reacher.JOINT1_ACCEPT
    assert random_worst <= reacher.JOINT1_ACCEPT
