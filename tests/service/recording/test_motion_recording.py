"""What a robotics user reads first in a recording, checked against values computed here by hand: joint
angles and rates over time, the motor torques (control x the MJCF's gear of 200), the tracking error
(realized - decoded), the target (the original's end moved by the ask), the arm in 3-D (the fingertip
geom where the analytic kinematics put it), nav2d's cells and goal cell, and the words of Describe's bars."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest
from rerun.chunk import RrdReader

from nudge.domains import NAV2D, REACHER
from nudge.domains.reacher.spec import LINK0, LINK1, STEP
from service.recording.recorder import Recorder
from tools.synthetic_recordings import random_context, random_trajectory

D = 8
GEAR = 200.0
"""Reacher-v5's motor gear, read off its reacher.xml: N·m per unit of control."""


def columns(path: Path) -> dict[str, list]:
    """{entity: [record batches]} of a file's recording."""
    out = defaultdict(list)
    for c in RrdReader(path).stream().to_chunks():
        out[c.entity_path].append(c.to_record_batch())
    return out


def values(batches, component: str) -> list:
    """A component's rows, from the batches that hold it (a geom's shape and its poses are apart)."""
    return [v for rb in batches if component in rb.schema.names for v in rb.column(component).to_pylist()]


def scalars(batches, k: int = 0) -> np.ndarray:
    """Series ``k`` of an entity (one per field of its plot), in step order."""
    rows = [(s, v) for rb in batches if "Scalars:scalars" in rb.schema.names
            for s, v in zip(rb.column("step").to_pylist(), rb.column("Scalars:scalars").to_pylist())]
    return np.array([v[k] for _, v in sorted(rows)])


@pytest.fixture
def recorder(tmp_path):
    rng = np.random.default_rng(1)
    r = Recorder(tmp_path / "rec", {"reacher": random_context(rng, D), "nav2d": random_context(rng, D)})
    yield r
    r.close()


def reacher_trajectory(rng) -> np.ndarray:
    """States with angles in a range that keeps the elbow off its limit."""
    t = random_trajectory(rng, REACHER)
    t[:, 1] = np.clip(t[:, 1], -2.5, 2.5)
    return t


def test_adjust_holds_joint_series_torques_tracking_error_target_and_arm(recorder):
    rng = np.random.default_rng(2)
    original, adjusted = reacher_trajectory(rng), reacher_trajectory(rng)
    realized = adjusted + rng.normal(scale=0.01, size=adjusted.shape).astype(np.float32)
    actions = rng.uniform(-1.5, 1.5, size=(50, 2)).astype(np.float32)  # beyond ±1: clipped as MuJoCo does
    path = recorder.adjust(domain=REACHER, original=original, adjusted=adjusted, realized=realized,
                           point_before=rng.normal(size=D), point_after=rng.normal(size=D),
                           feedback_vector=rng.normal(size=D), feedback_text="reach higher", words=("none", "up"),
                           summary="passed", actions=actions)
    c = columns(path)
    # joint angles (rad) and rates (rad/s) of every trajectory, over 51 steps
    for name, tr in (("original", original), ("adjusted", adjusted), ("realized", realized)):
        np.testing.assert_allclose(scalars(c[f"/series/rad/{name}"], 0), tr[:, 0], atol=1e-6)  # theta1
        np.testing.assert_allclose(scalars(c[f"/series/rad/{name}"], 1), tr[:, 1], atol=1e-6)  # theta2
        np.testing.assert_allclose(scalars(c[f"/series/rad_s/{name}"], 1), tr[:, 3], atol=1e-6)  # theta2_dot
    names = values(c["/series/rad/realized"], "SeriesPoints:names")[0]
    assert names == ["theta1 realized", "theta2 realized"]
    # torques: the control clipped to ±1, times the gear
    np.testing.assert_allclose(scalars(c["/series/torque/realized"], 0), np.clip(actions[:, 0], -1, 1) * GEAR, rtol=1e-5)
    np.testing.assert_allclose(scalars(c["/series/torque/realized"], 1), np.clip(actions[:, 1], -1, 1) * GEAR, rtol=1e-5)
    assert values(c["/series/torque/realized"], "SeriesLines:names")[0] == ["joint0 (motor0)", "joint1 (motor1)"]
    # tracking error: realized minus decoded, per joint angle, and the fingertip's distance in cm
    np.testing.assert_allclose(scalars(c["/series/tracking/realized"], 0), realized[:, 0] - adjusted[:, 0], atol=1e-6)
    np.testing.assert_allclose(scalars(c["/series/tracking/realized"], 1), realized[:, 1] - adjusted[:, 1], atol=1e-6)
    tip = lambda t: np.stack([LINK0 * np.cos(t[:, 0]) + LINK1 * np.cos(t[:, 0] + t[:, 1]),  # noqa: E731
                              LINK0 * np.sin(t[:, 0]) + LINK1 * np.sin(t[:, 0] + t[:, 1])], axis=1)
    np.testing.assert_allclose(scalars(c["/series/tracking_tip/realized"]),
                               100 * np.linalg.norm(tip(realized.astype(np.float64)) - tip(adjusted.astype(np.float64)), axis=1),
                               rtol=1e-4, atol=1e-6)
    # the target: where the original ends, 5 cm up ("reach higher" is one STEP along +y)
    goal = tip(original.astype(np.float64))[-1] + [0.0, STEP]
    mark = np.array(values(c["/plane/target/mark"], "Points2D:positions")[0])
    np.testing.assert_allclose(mark, [goal] * 3, atol=1e-6)
    # the arm in 3-D: the MJCF's fingertip sphere follows the realized angles, 1 cm above the floor; the
    # links are capsules of radius 1 cm; the target sphere sits at the target
    fingertip = np.array(values(c["/arm/geoms/fingertip"], "Transform3D:translation"))[:, 0]
    np.testing.assert_allclose(fingertip[:, :2], tip(realized.astype(np.float64)), atol=1e-5)
    np.testing.assert_allclose(fingertip[:, 2], 0.01, atol=1e-9)
    assert len(fingertip) == 51
    link0 = values(c["/arm/geoms/link0"], "Capsules3D:radii")
    np.testing.assert_allclose(link0, [[0.01]])
    target = np.array(values(c["/arm/geoms/target"], "Transform3D:translation"))
    np.testing.assert_allclose(target.reshape(-1, 3)[0], [*goal, 0.01], atol=1e-6)
    text = str(values(c["/text/request"], "TextDocument:text")[0])
    assert "**target**" in text and "neither its states nor the request" in text


def test_an_unverified_adjust_has_no_torques_nor_tracking_error(recorder):
    rng = np.random.default_rng(3)
    path = recorder.adjust(domain=REACHER, original=reacher_trajectory(rng), adjusted=reacher_trajectory(rng),
                           realized=None, point_before=rng.normal(size=D), point_after=rng.normal(size=D),
                           feedback_vector=rng.normal(size=D), feedback_text="move left", words=("left", "none"),
                           summary=None)
    c = columns(path)
    assert not any(e.startswith(("/series/torque", "/series/tracking")) for e in c)
    assert "/series/rad/adjusted" in c and "/arm/geoms/link1" in c  # the decoded one replays


def test_nav2d_draws_its_cells_the_goal_cell_and_the_walk_move_by_move(recorder):
    rng = np.random.default_rng(4)
    cell = 1 / 30
    original = np.full((61, 2), 10 * cell, np.float32)  # stays on cell (10, 10)
    walk = np.clip(original + np.arange(61)[:, None] * [cell, 0.0], 0, 1).astype(np.float32)
    path = recorder.adjust(domain=NAV2D, original=original, adjusted=walk, realized=walk,
                           point_before=rng.normal(size=D), point_after=rng.normal(size=D),
                           feedback_vector=rng.normal(size=D), feedback_text="move 7 right and 3 down",
                           words=("right_7", "down_3"), summary="passed")
    c = columns(path)
    # 32 vertical and 32 horizontal cell lines: the 31 cells' edges, half a cell beyond each wall
    lines = np.array(values(c["/plane/axes/cells"], "LineStrips2D:strips")[0])
    assert len(lines) == 64
    xs = sorted(set(np.round(lines[:32, 0, 0] / cell, 6)))
    np.testing.assert_allclose(xs, np.arange(32) - 0.5, atol=1e-6)
    goal = np.array(values(c["/plane/target/cell"], "Boxes2D:centers")[0][0])
    np.testing.assert_allclose(goal, [17 * cell, 7 * cell], atol=1e-9)
    np.testing.assert_allclose(values(c["/plane/target/cell"], "Boxes2D:half_sizes")[0][0], [cell / 2] * 2, atol=1e-9)
    trail = values(c["/plane/realized/trail"], "LineStrips2D:strips")
    assert [len(s[0]) for s in trail] == list(range(1, 62)), "step t shows the walk up to t"
    np.testing.assert_allclose(scalars(c["/series/arena/realized"], 0), walk[:, 0] * 30, atol=1e-4)  # x, in cells
    assert not any(e.startswith("/arm") or e.startswith("/series/torque") for e in c), "nav2d has no body model"


def test_the_plane_axes_are_in_display_units(recorder):
    rng = np.random.default_rng(5)
    from tools.synthetic_recordings import call

    c = columns(call(recorder, "adjust", REACHER, rng, D))
    labels = values(c["/plane/axes/values"], "Points2D:labels")[0]
    # the reacher's workspace is the 21 cm disk: ticks every 5 cm, -20 .. 20 on both axes
    assert labels == ["-20", "-15", "-10", "-5", "0", "5", "10", "15", "20"] * 2
    titles = values(c["/plane/axes/titles"], "Points2D:labels")[0]
    assert titles == ["x (cm)", "5 cm", "y (cm)"]


def test_describe_labels_its_bars_with_words(recorder):
    rng = np.random.default_rng(6)
    dist = {"x": np.array([0.7, 0.2, 0.1]), "y": np.array([0.1, 0.3, 0.6])}
    path = recorder.describe(domain=REACHER, before=reacher_trajectory(rng), after=reacher_trajectory(rng),
                             point_before=rng.normal(size=D), point_after=rng.normal(size=D), text="move left",
                             distributions=dist, confidence=0.42)
    c = columns(path)
    assert values(c["/words/x/words"], "Points2D:labels")[0] == ["left", "none", "right"]
    heights = np.array(values(c["/words/y/bars"], "Boxes2D:half_sizes")[0])[:, 1] * 2
    np.testing.assert_allclose(heights, dist["y"], atol=1e-6)
    assert values(c["/words/y/values"], "Points2D:labels")[0][0] == "0.60"


def test_extrapolate_draws_every_lambda_over_time(recorder):
    rng = np.random.default_rng(7)
    lam = np.array([0.0, 1.0, 2.0])
    trajectories = np.stack([reacher_trajectory(rng) for _ in lam])
    path = recorder.extrapolate(domain=REACHER, original=reacher_trajectory(rng), lambdas=lam, trajectories=trajectories,
                                realized=[None, trajectories[1], trajectories[2]], points=rng.normal(size=(3, D)),
                                point_before=rng.normal(size=D), feedback_vector=rng.normal(size=D),
                                feedback_text="move right", words=("right", "none"),
                                actions=[None, np.zeros((50, 2)), np.ones((50, 2))])
    c = columns(path)
    for k in range(3):
        np.testing.assert_allclose(scalars(c[f"/series/rad/lambda_{k}"]), trajectories[k][:, 0], atol=1e-6)
    assert "/series/tracking/lambda_0" not in c and "/series/tracking/lambda_2" in c
    np.testing.assert_allclose(scalars(c["/series/torque/lambda_2"], 1), np.full(50, GEAR))
    assert values(c["/series/torque/lambda_2"], "SeriesLines:names")[0] == ["joint0 (motor0) λ=2", "joint1 (motor1) λ=2"]
    # the body replays λ = 1, the ask itself, as it was executed
    fingertip = np.array(values(c["/arm/geoms/fingertip"], "Transform3D:translation"))[:, 0]
    t = trajectories[1].astype(np.float64)
    np.testing.assert_allclose(fingertip[-1, :2], [LINK0 * np.cos(t[-1, 0]) + LINK1 * np.cos(t[-1, 0] + t[-1, 1]),
                                                   LINK0 * np.sin(t[-1, 0]) + LINK1 * np.sin(t[-1, 0] + t[-1, 1])],
                               atol=1e-5)


def test_rotation_matrices_become_the_quaternions_they_are():
    from service.recording.arm import quaternions

    rng = np.random.default_rng(8)
    q = rng.normal(size=(200, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    x, y, z, w = q.T
    # the rotation matrix of (x, y, z, w), written out
    m = np.stack([np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
                  np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
                  np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1)], -2)
    got = quaternions(m)
    # q and -q are the same rotation
    np.testing.assert_allclose(np.abs((got * q).sum(axis=1)), 1.0, atol=1e-9)
