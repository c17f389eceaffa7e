"""A caller's own trajectory into the model's layout (nudge.inputs): units, unwrapping, whole turns, the
long way round, and batches. Expected values by hand."""

from __future__ import annotations

import numpy as np
import pytest

from nudge.domains import NAV2D, REACHER
from nudge.domains.reacher.spec import SHOULDER_LIMIT, fingertip
from nudge.errors import InvalidInput
from nudge.inputs import InputLayout, prepare

T = np.arange(51) * 0.02


def reach(theta1, rate1, theta2=0.5):
    return np.column_stack([theta1, np.full(51, theta2), rate1, np.zeros(51)])


def test_cells_become_arena_units():
    cells = np.column_stack([np.arange(61) % 31, np.full(61, 15.0)])
    out = prepare(NAV2D, cells, InputLayout(unit="cells"))
    np.testing.assert_allclose(out.trajectory[:, 1], 0.5)  # cell 15 of 0..30 is the middle
    np.testing.assert_allclose(out.trajectory[30, 0], 1.0)
    assert "x, y from cells to arena (÷ 30)" in out.note
    assert prepare(NAV2D, cells / 30, InputLayout(unit="arena")).note == ""


def test_an_unknown_unit_is_refused_naming_the_known_ones():
    with pytest.raises(InvalidInput, match=r"unit 'deg' is not one reacher reads; expected one of \['rad', 'rad/s'\]"):
        prepare(REACHER, np.zeros((51, 4)), InputLayout(unit="deg"))
    with pytest.raises(InvalidInput, match=r"\['arena', 'cells'\]"):
        prepare(NAV2D, np.zeros((61, 2)), InputLayout(unit="m"))


def test_angles_read_back_with_atan2_are_unwrapped_through_pi():
    # the shoulder turns at 0.8 rad/s from 2.5 rad: it passes π at 0.8 s, where atan2 jumps to -π
    theta1 = 2.5 + 0.8 * T
    wrapped = np.arctan2(np.sin(theta1), np.cos(theta1))
    assert np.abs(np.diff(wrapped)).max() > 6  # the jump is there
    out = prepare(REACHER, reach(wrapped, np.full(51, 0.8)), InputLayout())
    np.testing.assert_allclose(out.trajectory[:, 0], theta1, atol=1e-5)
    assert "unwrapped theta1 at 1 state" in out.note


def test_whole_turns_are_shifted_away_without_changing_the_path():
    theta1 = 0.3 + 1.0 * T + 4 * np.pi  # two turns on: the same arm, the same fingertip path
    out = prepare(REACHER, reach(theta1, np.full(51, 1.0)), InputLayout())
    np.testing.assert_allclose(out.trajectory[:, 0], 0.3 + 1.0 * T, atol=1e-5)
    assert "theta1 shifted by -2 turns" in out.note
    np.testing.assert_allclose(fingertip(out.trajectory[:, 0], out.trajectory[:, 1]),
                               fingertip(theta1, np.full(51, 0.5)), atol=1e-5)


def test_the_long_way_round_is_refused_naming_the_range():
    theta1 = 4.0 * T  # from 0 to 4 rad: past π and the limit
    with pytest.raises(InvalidInput) as e:
        prepare(REACHER, reach(theta1, np.full(51, 4.0)), InputLayout())
    text = str(e.value)
    assert "long way round" in text and f"±{SHOULDER_LIMIT:g} rad" in text and "theta1" in text
    first = int(np.flatnonzero(theta1 > SHOULDER_LIMIT)[0])
    assert f"at state {first}" in text


def test_a_limited_elbow_is_not_shifted_round():
    out = prepare(REACHER, reach(0.1 + 0 * T, np.zeros(51), theta2=3.2), InputLayout())
    np.testing.assert_allclose(out.trajectory[:, 1], 3.2, atol=1e-6)  # not 3.2 - 2π: the joint cannot go round


def test_non_finite_and_wrong_width_are_refused():
    x = reach(0.1 + 0 * T, np.zeros(51))
    x[7, 2] = np.nan
    with pytest.raises(InvalidInput, match="non-finite value .* at state 7, field 'theta1_dot'"):
        prepare(REACHER, x, InputLayout(dt=0.02))
    with pytest.raises(InvalidInput, match=r"shape \[51, 3\]; expected \[states, 4\]"):
        prepare(REACHER, np.zeros((51, 3)), InputLayout())


def test_a_batch_is_prepared_item_by_item():
    t = np.arange(101) * 0.01
    one = np.column_stack([0.2 + 0.3 * t, 0.1 + 0 * t, 0.3 + 0 * t, 0 * t])
    two = one.copy()
    two[:, 0] += 2 * np.pi
    out = prepare(REACHER, np.stack([one, two]), InputLayout(dt=0.01))
    assert out.trajectory.shape == (2, 51, 4)
    np.testing.assert_allclose(out.trajectory[0], out.trajectory[1], atol=1e-5)
    assert out.note.startswith("[0] resampled") and "[1] resampled" in out.note and "shifted by -1 turn" in out.note
    with pytest.raises(InvalidInput, match=r"trajectory\[1\]"):
        prepare(REACHER, np.stack([one, np.full_like(one, np.inf)]), InputLayout(dt=0.01))
