"""Anchored decoding over a real server: Adjust and Extrapolate start at the request's first state, the
verified actions replay in Gymnasium's Reacher-v5 from there, plain decoding is the paper's D(E(tau) + E_l(f))
and anchored is nudge.anchoring.anchor of it, computed here with onnxruntime from the same ONNX files."""

from __future__ import annotations

import grpc
import numpy as np
import pytest

from nudge.anchoring import anchor
from nudge.domains import NAV2D, REACHER
from nudge.domains.nav2d.grid import cells_of
from nudge.domains.nav2d.spec import CELL
from nudge.v1 import nudge_pb2 as pb
from tests.support.rpc import TIMEOUT, array, example, rpc_error, stub, tensor

L = REACHER.layout
Q = [L.column("theta1"), L.column("theta2")]
V = [L.column("theta1_dot"), L.column("theta2_dot")]


@pytest.fixture(scope="module")
def gym_trajectory() -> np.ndarray:
    from training.evaluate.gymnasium_episodes import record

    g = record(5)
    assert len(g.first) > 0, "no Gymnasium pair was kept"
    return g.first[0].astype(np.float32)


@pytest.fixture(scope="module")
def reacher_model(artifacts):
    from service.models import load_domain

    return load_domain(artifacts / "reacher")


def _trajectories(gym_trajectory):
    return {"example": example("reacher"), "gymnasium": gym_trajectory}


def _replay_in_gymnasium(first_state: np.ndarray, actions: np.ndarray) -> np.ndarray:
    import gymnasium as gym
    import mujoco

    env = gym.make("Reacher-v5")
    try:
        env.reset(seed=0)
        u = env.unwrapped
        qpos, qvel = u.data.qpos.copy(), u.data.qvel.copy()
        qpos[:2] = first_state[Q]
        qvel[:2] = first_state[V]
        qvel[2:4] = 0.0
        u.set_state(qpos, qvel)
        for a in actions:
            env.step(np.asarray(a, np.float32))
        mujoco.mj_kinematics(u.model, u.data)
        return u.data.body("fingertip").xpos[:2].copy()
    finally:
        env.close()


@pytest.mark.parametrize("which", ["example", "gymnasium"])
def test_reacher_adjust_is_anchored_and_its_actions_replay_in_gymnasium(server, gym_trajectory, which):
    x = _trajectories(gym_trajectory)[which]
    r = stub(server).Adjust(pb.AdjustRequest(domain="reacher", trajectory=tensor(x), feedback="reach higher",
                                             verify=True), timeout=TIMEOUT)
    assert r.decoding == pb.DECODING_ANCHORED
    adjusted = array(r.trajectory)
    np.testing.assert_array_equal(adjusted[0], x[0])
    assert not np.array_equal(adjusted, x), "anchored Adjust changed nothing"
    v = r.verification
    actions = array(v.actions)
    assert actions.shape == (L.length - 1, 2)
    realized = array(v.realized)
    np.testing.assert_allclose(realized[0], x[0], atol=1e-6)  # executed from the caller's first state
    tip = _replay_in_gymnasium(x[0].astype(np.float64), actions)
    assert np.linalg.norm(tip - np.array([v.realized_final.x, v.realized_final.y])) < 1e-3


@pytest.mark.parametrize("which", ["example", "gymnasium"])
def test_extrapolate_is_anchored_and_lambda_zero_is_the_request(server, gym_trajectory, which):
    x = _trajectories(gym_trajectory)[which]
    req = pb.ExtrapolateRequest(domain="reacher", trajectory=tensor(x), feedback="move right",
                                lambdas=[0.0, 0.5, 1.0, 2.0])
    r = stub(server).Extrapolate(req, timeout=TIMEOUT)
    assert r.decoding == pb.DECODING_ANCHORED
    assert len(r.steps) == 4
    for step in r.steps:
        np.testing.assert_array_equal(array(step.trajectory)[0], x[0])
    np.testing.assert_allclose(array(r.steps[0].trajectory), x, atol=1e-6)
    assert np.abs(array(r.steps[3].trajectory) - x).max() > 1e-4


@pytest.mark.parametrize("which", ["example", "gymnasium"])
def test_plain_and_anchored_match_the_onnx_graphs(server, reacher_model, gym_trajectory, which):
    x = _trajectories(gym_trajectory)[which]
    m, dom = reacher_model, REACHER
    label = dom.parse("move up and to the right")
    z = m.trajectory_encoder(x[None])
    v = m.feedback_encoder(dom.vocab.bag_of_words([label]))
    recon, moved = m.trajectory_decoder(z)[0], m.trajectory_decoder(z + v)[0]
    s = stub(server)
    plain = s.Adjust(pb.AdjustRequest(domain="reacher", trajectory=tensor(x), feedback="move up and to the right",
                                      decoding=pb.DECODING_PLAIN), timeout=TIMEOUT)
    assert plain.decoding == pb.DECODING_PLAIN
    np.testing.assert_allclose(array(plain.trajectory), moved, atol=1e-5)
    np.testing.assert_allclose(array(plain.point_before), z[0], atol=1e-5)
    np.testing.assert_allclose(array(plain.point_after), (z + v)[0], atol=1e-5)
    for decoding in (pb.DECODING_ANCHORED, pb.DECODING_UNSPECIFIED):
        anchored = s.Adjust(pb.AdjustRequest(domain="reacher", trajectory=tensor(x),
                                             feedback="move up and to the right", decoding=decoding), timeout=TIMEOUT)
        assert anchored.decoding == pb.DECODING_ANCHORED
        np.testing.assert_allclose(array(anchored.trajectory), anchor(dom.layout, x, recon, moved), atol=1e-5)


@pytest.mark.parametrize("method", ["Adjust", "Extrapolate"])
def test_unknown_decoding_is_invalid_argument(server, method):
    x = tensor(example("reacher"))
    if method == "Adjust":
        req = pb.AdjustRequest(domain="reacher", trajectory=x, feedback="reach higher", decoding=7)
    else:
        req = pb.ExtrapolateRequest(domain="reacher", trajectory=x, feedback="reach higher", lambdas=[1.0],
                                    decoding=7)
    e = rpc_error(getattr(stub(server), method), req)
    assert e.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert "DECODING_ANCHORED" in e.details() and "7" in e.details()


def test_nav2d_adjust_verified_is_a_legal_walk_from_the_request_cell(server):
    x = example("nav2d")
    r = stub(server).Adjust(pb.AdjustRequest(domain="nav2d", trajectory=tensor(x),
                                             feedback=NAV2D.examples[0], verify=True), timeout=TIMEOUT)
    assert r.decoding == pb.DECODING_ANCHORED
    np.testing.assert_array_equal(array(r.trajectory)[0], x[0])
    realized = array(r.verification.realized)
    assert realized.shape == NAV2D.layout.shape
    cells = np.rint(realized / CELL)
    np.testing.assert_allclose(realized, cells * CELL, atol=1e-6)  # every state on a cell
    assert (np.abs(np.diff(cells, axis=0)).sum(axis=1) <= 1).all()  # at most one cell per step
    assert ((cells >= 0) & (cells <= 30)).all()
    np.testing.assert_array_equal(cells[0], cells_of(x[:1])[0])
    np.testing.assert_allclose([r.verification.realized_final.x, r.verification.realized_final.y],
                               realized[-1], atol=1e-6)
    assert len(r.verification.illegal_steps) == 0 and len(r.verification.off_grid_states) == 0


def test_every_engine_decoding_has_a_wire_enum_and_back():
    from nudge import wire
    from service.engine import DECODINGS

    assert set(wire.DECODINGS) == set(DECODINGS)
    assert {wire.DECODING_NAMES[v] for v in wire.DECODINGS.values()} == set(DECODINGS)
