"""Conversations over a socket: turns carry their history, any replica answers any turn, totals and
returns are checked by hand from the answers' own executed behaviours, and histories that do not fit the
request are refused naming what was expected."""

from __future__ import annotations

import grpc
import numpy as np
import pytest

from nudge.v1 import nudge_pb2 as pb
from tests.support.rpc import TIMEOUT, array, example, rpc_error, stub, tensor

CELLS_PER_UNIT = 30  # nav2d's arena is 30 cells across (display_scale)


def turn(server, domain, trajectory, feedback, start, turns, **kw) -> pb.AdjustResponse:
    conv = pb.Conversation(start=tensor(start), turns=turns)
    return stub(server).Adjust(pb.AdjustRequest(domain=domain, trajectory=tensor(trajectory), feedback=feedback,
                                                conversation=conv, **kw), timeout=TIMEOUT)


def cells(trajectory: np.ndarray) -> np.ndarray:
    """nav2d's final cell, by hand: the last state's (x, y) in arena units times the cells per unit."""
    return np.rint(trajectory[-1, :2] * CELLS_PER_UNIT)


def test_turns_refer_back_and_any_replica_answers_any_turn(server, artifacts, start_server):
    other = start_server(artifacts)
    tau = example("nav2d")
    t1 = turn(server, "nav2d", tau, "move 3 right", tau, [], verify=True)
    assert t1.turn.kind == pb.TURN_KIND_NEW and (t1.turn.ask.dx, t1.turn.ask.dy) == (3.0, 0.0)
    e1 = array(t1.turn.executed)
    # the executed behaviour is the verification's realized walk, and the total is measured from it
    np.testing.assert_array_equal(e1, array(t1.verification.realized))
    assert (t1.turn.total.dx, t1.turn.total.dy) == tuple(cells(e1) - cells(tau))
    # turn 2 on another replica: "again" is the last change again, from where turn 1 left the robot
    t2 = turn(other, "nav2d", e1, "again", tau, [t1.turn], verify=True)
    same = turn(server, "nav2d", e1, "again", tau, [t1.turn], verify=True)
    np.testing.assert_array_equal(array(t2.trajectory), array(same.trajectory))
    assert t2.turn.kind == pb.TURN_KIND_MORE and list(t2.turn.refers_to) == [1]
    assert "again" in t2.turn.read_as and t2.reading.path == pb.READING_PATH_CONVERSATION
    assert (t2.turn.ask.dx, t2.turn.ask.dy) == (3.0, 0.0)
    intended = (t2.turn.intended_total.dx, t2.turn.intended_total.dy, t2.turn.intended_total.sized)
    if t1.turn.passed and t2.turn.passed:  # both met: the target is both changes
        assert intended == (6.0, 0.0, True)
    else:  # a target not reached is none: the next turn aims from what was measured (tiny models miss)
        assert intended == (t2.turn.total.dx, t2.turn.total.dy, False)
    assert (t2.turn.total.dx, t2.turn.total.dy) == tuple(cells(array(t2.turn.executed)) - cells(tau))
    # undo: exactly the behaviour turn 1 executed, and the answer says which turn it undid
    t3 = turn(other, "nav2d", array(t2.turn.executed), "undo", tau, [t1.turn, t2.turn], verify=True)
    assert t3.turn.kind == pb.TURN_KIND_UNDO and list(t3.turn.refers_to) == [2] and "undoes turn 2" in t3.turn.read_as
    np.testing.assert_array_equal(array(t3.trajectory), e1)
    np.testing.assert_array_equal(array(t3.turn.executed), e1)


def test_a_replacement_starts_from_the_behaviour_before_the_turn_it_replaces(server):
    tau = example("nav2d")
    t1 = turn(server, "nav2d", tau, "move 2 up", tau, [], verify=True)
    t2 = turn(server, "nav2d", array(t1.turn.executed), "no, I meant down", tau, [t1.turn], verify=True)
    assert t2.turn.kind == pb.TURN_KIND_REPLACE and t2.turn.started_from == 0
    assert (t2.turn.ask.dx, t2.turn.ask.dy) == (0.0, -2.0)  # the replaced change's size, the new direction
    # judged from the start (the behaviour it started from), not from turn 1's
    v = t2.verification
    assert (v.original_final.x, v.original_final.y) == pytest.approx(tuple(tau[-1, :2]), abs=1e-6)


def test_a_reacher_turn_aims_at_the_conversations_total(server):
    tau = example("reacher")
    t1 = turn(server, "reacher", tau, "move 2 cm to the left", tau, [], verify=True)
    e1 = array(t1.turn.executed)
    t2 = turn(server, "reacher", e1, "1 cm more", tau, [t1.turn], verify=True)
    # the change executed from turn 1's behaviour is the target (3 cm left of the start) minus where turn 1
    # ended, both read from the answers' own final positions (metres)
    start, here = np.array([t1.verification.original_final.x, t1.verification.original_final.y]), \
        np.array([t1.verification.realized_final.x, t1.verification.realized_final.y])
    aimed = (start + [-0.03, 0.0]) - here if t1.turn.intended_total.sized else np.array([-0.01, 0.0])
    asked = t2.verification.asked_change
    assert (asked.x, asked.y) == pytest.approx(tuple(aimed), abs=1e-6)
    assert (t2.turn.ask.dx, t2.turn.ask.dy) == pytest.approx((-1.0, 0.0))


def test_info_states_the_bounds(server):
    limits = stub(server).Info(pb.InfoRequest(), timeout=TIMEOUT).limits
    assert limits.max_turns == 32 and limits.max_conversation_bytes == 256 * 1024


def refused(server, request) -> str:
    e = rpc_error(stub(server).Adjust, request)
    assert e.code() == grpc.StatusCode.INVALID_ARGUMENT
    return e.details()


def test_a_reference_as_the_first_turn_is_refused(server):
    tau = example("reacher")
    details = refused(server, pb.AdjustRequest(domain="reacher", trajectory=tensor(tau), feedback="undo",
                                               conversation=pb.Conversation(start=tensor(tau))))
    assert "first" in details and "nothing to refer to" in details
    # outside a conversation "undo" is refused too, saying that a call stands alone
    details = refused(server, pb.AdjustRequest(domain="reacher", trajectory=tensor(tau), feedback="undo"))
    assert "earlier" in details


def test_histories_that_do_not_fit_are_refused(server):
    reacher, nav = example("reacher"), example("nav2d")
    t1 = turn(server, "nav2d", nav, "move 1 up", nav, [])
    # a nav2d turn sent with a reacher request
    details = refused(server, pb.AdjustRequest(domain="reacher", trajectory=tensor(reacher), feedback="again",
                                               conversation=pb.Conversation(start=tensor(reacher), turns=[t1.turn])))
    assert "nav2d" in details
    # a start of another layout
    details = refused(server, pb.AdjustRequest(domain="reacher", trajectory=tensor(reacher), feedback="again",
                                               conversation=pb.Conversation(start=tensor(nav))))
    assert "conversation.start" in details and "51" in details
    # a start that is another behaviour than the trajectory's (its first state differs)
    other = reacher.copy()
    other[:, 0] += 0.1
    details = refused(server, pb.AdjustRequest(domain="nav2d", trajectory=tensor(nav), feedback="again",
                                               conversation=pb.Conversation(start=tensor(nav + 0.1), turns=[t1.turn])))
    assert "first state" in details


def test_the_bounds_are_enforced(server):
    nav = example("nav2d")
    t1 = turn(server, "nav2d", nav, "move 1 up", nav, [])
    details = refused(server, pb.AdjustRequest(domain="nav2d", trajectory=tensor(nav), feedback="again",
                                               conversation=pb.Conversation(start=tensor(nav), turns=[t1.turn] * 33)))
    assert "33" in details and "max_turns" in details
    big = pb.Turn()
    big.CopyFrom(t1.turn)
    big.feedback = "x" * 300_000
    details = refused(server, pb.AdjustRequest(domain="nav2d", trajectory=tensor(nav), feedback="again",
                                               conversation=pb.Conversation(start=tensor(nav), turns=[big])))
    assert "max_conversation_bytes" in details


def test_plain_decoding_and_batches_are_refused(server):
    nav = example("nav2d")
    details = refused(server, pb.AdjustRequest(domain="nav2d", trajectory=tensor(nav), feedback="move 1 up",
                                               decoding=pb.DECODING_PLAIN, conversation=pb.Conversation()))
    assert "anchored" in details
    details = refused(server, pb.AdjustRequest(domain="nav2d", trajectory=tensor(np.stack([nav, nav])),
                                               feedback="move 1 up", conversation=pb.Conversation()))
    assert "conversation" in details


def test_a_recorded_turn_writes_the_whole_conversation_on_one_time_line(server, tmp_path):
    from rerun.chunk import RrdReader

    from clients.client import NudgeClient

    tau = example("nav2d")
    t1 = turn(server, "nav2d", tau, "move 2 right", tau, [], verify=True)
    t2 = turn(server, "nav2d", array(t1.turn.executed), "again", tau, [t1.turn], verify=True, record=True)
    assert t2.recording.startswith("conversation-nav2d-")
    with NudgeClient(server.address, timeout=TIMEOUT) as c:  # fetched like any other recording
        c.fetch_recording(t2.recording, tmp_path / "c.rrd")
    turns = [v for ch in RrdReader(tmp_path / "c.rrd").stream().to_chunks() if ch.entity_path == "/text/turn"
             for rb in [ch.to_record_batch()] if "turn" in rb.schema.names for v in rb.column("turn").to_pylist()]
    assert turns == [0, 1, 2]  # the start, then both turns in order
