"""A conversation in one recording: the original and every turn in order on the ``turn`` time line, with
synthetic turns (the dialogue itself is not the recorder's)."""

from __future__ import annotations

from collections import defaultdict

import numpy as np
import pytest
from rerun.chunk import RrdReader

from nudge.domains import NAV2D, REACHER
from nudge.domains.reacher.spec import LINK0, LINK1
from nudge.errors import InvalidInput
from service.recording.conversation import Turn
from service.recording.recorder import Recorder
from tools.synthetic_recordings import random_context, random_trajectory

D = 8


@pytest.fixture
def recorder(tmp_path):
    rng = np.random.default_rng(0)
    r = Recorder(tmp_path / "rec", {"reacher": random_context(rng, D), "nav2d": random_context(rng, D)})
    yield r
    r.close()


def batches(path):
    out = defaultdict(list)
    for c in RrdReader(path).stream().to_chunks():
        out[c.entity_path].append(c.to_record_batch())
    return out


def column(bs, name):
    return [v for rb in bs if name in rb.schema.names for v in rb.column(name).to_pylist()]


def test_every_turn_is_drawn_in_order_on_the_turn_timeline(recorder):
    rng = np.random.default_rng(1)
    original = random_trajectory(rng, REACHER)
    states = [random_trajectory(rng, REACHER) for _ in range(3)]
    turns = [Turn("turn 1", "reach higher", states[0], "passed", np.array([0.0, 0.05])),
             ("turn 2", "move right", states[1], "failed: moved 1.0 cm"),
             ("turn 3", "move a bit to the left", states[2], "")]
    path = recorder.conversation(domain=REACHER, original=original, turns=turns)
    assert path.name.startswith("conversation-reacher-")
    c = batches(path)
    # turn 0 is the original, turns 1..3 follow in the order given
    assert column(c["/text/turn"], "turn") == [0, 1, 2, 3]
    texts = [str(t) for t in column(c["/text/turn"], "TextDocument:text")]
    assert "the original" in texts[0] and "reach higher" in texts[1] and "failed: moved 1.0 cm" in texts[2]
    assert "not verified" in texts[3]
    ends = [LINK0 * np.exp(1j * t[-1, 0]) + LINK1 * np.exp(1j * (t[-1, 0] + t[-1, 1]))
            for t in [original, *states]]
    xs = [v[0] for v in column(c["/series/turn_end/x"], "Scalars:scalars")]
    ys = [v[0] for v in column(c["/series/turn_end/y"], "Scalars:scalars")]
    np.testing.assert_allclose(xs, [100 * e.real for e in ends], atol=1e-4)  # cm
    np.testing.assert_allclose(ys, [100 * e.imag for e in ends], atol=1e-4)
    # every turn's path stays on the plane; the current turn's is on the time line
    assert all(f"/plane/turns/{k}" in c for k in (1, 2, 3))
    assert column(c["/plane/turn/path"], "turn") == [0, 1, 2, 3]
    # turn 1 named its change: an arrow from the original's end; the others clear it
    arrows = column(c["/plane/turn/asked"], "Arrows2D:vectors")
    np.testing.assert_allclose(arrows[0], [[0.0, 0.05]])
    # the arm takes each turn's final pose, one row per turn
    assert len(column(c["/arm/geoms/fingertip"], "Transform3D:translation")) == 4
    table = column(c["/text/turns"], "TextDocument:text")[0]
    table = table[0] if isinstance(table, list) else table
    assert table.count("\n| ") == 5 and "move a bit to the left" in table  # header, rule, original, 3 turns


def test_a_nav2d_conversation_and_bad_turns(recorder):
    rng = np.random.default_rng(2)
    path = recorder.conversation(domain=NAV2D, original=random_trajectory(rng, NAV2D),
                                 turns=[("turn 1", "move 2 left", random_trajectory(rng, NAV2D), "passed")])
    c = batches(path)
    assert not any(e.startswith("/arm") for e in c) and "/plane/axes/cells" in c
    with pytest.raises(InvalidInput, match="at least one turn"):
        recorder.conversation(domain=NAV2D, original=random_trajectory(rng, NAV2D), turns=[])
    with pytest.raises(InvalidInput, match=r"turn 0 states has shape \(3, 2\)"):
        recorder.conversation(domain=NAV2D, original=random_trajectory(rng, NAV2D),
                              turns=[("turn 1", "x", np.zeros((3, 2)), "")])
    with pytest.raises(InvalidInput, match="expected a Turn"):
        recorder.conversation(domain=NAV2D, original=random_trajectory(rng, NAV2D), turns=[42])
