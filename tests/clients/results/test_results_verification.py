"""A verification as the client reports it: every field of the server's verdict, None where unset."""

from __future__ import annotations

import numpy as np

from clients.arrays import to_tensor
from clients.results.verification import VerificationResult, verification_in, verification_of
from nudge.v1 import nudge_pb2 as pb


def verification(**fields) -> pb.Verification:
    return pb.Verification(
        passed=True, summary="tracked; moved 2.1 cm up", realized=to_tensor(np.zeros((5, 4))),
        actions=to_tensor(np.zeros((4, 2))), tracking_rmse=0.01, decoded_final=pb.Point2(x=0.1, y=0.2),
        realized_final=pb.Point2(x=0.1, y=0.21), original_final=pb.Point2(x=0.1, y=0.0),
        realized_change=pb.Point2(x=0.0, y=0.21), requested_direction=pb.Point2(x=0.0, y=1.0), angle_deg=3.0,
        angle_threshold_deg=45.0, direction_ok=True, **fields)


def test_every_field():
    v = verification_of(verification())
    assert isinstance(v, VerificationResult)
    assert (v.passed, v.summary, v.tracking_rmse, v.angle_deg, v.angle_threshold_deg, v.direction_ok) == \
        (True, "tracked; moved 2.1 cm up", 0.01, 3.0, 45.0, True)
    assert v.realized.shape == (5, 4) and v.actions.shape == (4, 2)
    assert (v.decoded_final, v.realized_final, v.original_final, v.realized_change, v.requested_direction) == \
        ((0.1, 0.2), (0.1, 0.21), (0.1, 0.0), (0.0, 0.21), (0.0, 1.0))
    assert v.illegal_steps == () and v.off_grid_states == ()


def test_nav2d_has_no_actions_and_older_servers_listed_illegal_steps():
    msg = verification(illegal_steps=[3], off_grid_states=[4, 5])
    msg.ClearField("actions")
    v = verification_of(msg)
    assert v.actions is None and v.illegal_steps == (3,) and v.off_grid_states == (4, 5)


def test_only_when_asked_for():
    assert verification_in(pb.AdjustResponse()) is None and verification_in(pb.ExtrapolationStep()) is None
    assert verification_in(pb.AdjustResponse(verification=verification())).passed
