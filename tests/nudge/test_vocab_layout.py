"""Vocabulary encoding and trajectory validation."""

import numpy as np
import pytest

from nudge.domains import get_domain
from nudge.domains.nav2d.grid import walk
from nudge.domains.nav2d.spec import CELL, GRID
from nudge.errors import InvalidInput


def test_bag_of_words_has_one_word_per_group():
    v = get_domain("nav2d").vocab
    labels = np.array([[0, 59], [30, 30]])
    bow = v.bag_of_words(labels)
    assert bow.shape == (2, v.size) == (2, 120)
    for s in v.slices:
        assert (bow[:, s].sum(axis=1) == 1).all()
    assert (v.argmax(bow) == labels).all()


def test_label_check_rejects_out_of_range():
    with pytest.raises(InvalidInput, match="outside group 'x'"):
        get_domain("reacher").vocab.check((3, 0))


def test_nav2d_displacement_bins():
    d = get_domain("nav2d")
    assert d.vocab.words_of(d.label_of_displacement(np.array([7, -3]) * CELL)) == ("right_7", "down_3")
    # +30 cells is the one difference the 60 bins cannot separate: it shares the top bin with +29
    assert d.label_of_displacement(np.array([30, -30]) * CELL) == (59, 0)


def test_reacher_displacement_bins():
    from nudge.domains.reacher.spec import STEP, direction_vector
    d = get_domain("reacher")
    want = [("right", "none"), ("right", "up"), ("none", "up"), ("left", "up"),
            ("left", "none"), ("left", "down"), ("none", "down"), ("right", "down")]
    for k in range(8):
        label = d.label_of_displacement(STEP * direction_vector(k))
        assert d.vocab.words_of(label) == want[k]
        assert np.allclose(d.direction_of(label), STEP * direction_vector(k))
    assert d.vocab.words_of(d.label_of_displacement(np.zeros(2))) == ("none", "none")


@pytest.mark.parametrize("name", ["reacher", "nav2d"])
def test_labels_of_whole_arrays_are_each_rows_label(name):
    from nudge.domains.reacher.spec import THRESHOLD

    d = get_domain(name)
    rng = np.random.default_rng(4)
    scale = THRESHOLD * 3 if name == "reacher" else 0.5
    rows = rng.uniform(-scale, scale, (300, 2))
    if name == "reacher":  # both edges of both thresholds, where digitize's side matters
        rows[:8] = [[-THRESHOLD, 0], [THRESHOLD, 0], [0, -THRESHOLD], [0, THRESHOLD],
                    [np.nextafter(-THRESHOLD, 0), 0], [np.nextafter(THRESHOLD, 0), 0], [0, 0], [1, -1]]
    want = np.array([d.label_of_displacement(r) for r in rows])
    np.testing.assert_array_equal(d.labels_of_displacements(rows), want)
    assert d.labels_of_displacements(np.zeros((0, 2))).shape == (0, len(d.vocab.groups))


def test_walk_is_legal_and_reaches_target():
    from nudge.domains.nav2d.grid import cells_of
    rng = np.random.default_rng(0)
    for _ in range(50):
        start, target = rng.integers(0, GRID, 2), rng.integers(0, GRID, 2)
        t = walk(tuple(start), tuple(target), rng)
        assert t.shape == get_domain("nav2d").layout.shape
        assert np.allclose(t[-1], target * CELL) and np.allclose(t[0], start * CELL)
        assert (np.abs(np.diff(cells_of(t), axis=0)).sum(axis=1) <= 1).all()


@pytest.mark.parametrize("domain", ["reacher", "nav2d"])
def test_layout_validation_names_what_was_expected(domain):
    layout = get_domain(domain).layout
    good = np.zeros(layout.shape, np.float32) + 0.5
    assert layout.validate(good).dtype == np.float32
    assert layout.validate(good[None], batched=True).shape == (1,) + layout.shape
    with pytest.raises(InvalidInput, match=rf"expected \({layout.length}, {layout.state_dim}\)"):
        layout.validate(good[:-1])
    with pytest.raises(InvalidInput, match="empty"):
        layout.validate(np.zeros((0,)))
    nan = good.copy()
    nan[3, 1] = np.nan
    with pytest.raises(InvalidInput, match=r"non-finite .* index \(3, 1\)"):
        layout.validate(nan)
    inf = good.copy()
    inf[0, 0] = np.inf
    with pytest.raises(InvalidInput, match="non-finite"):
        layout.validate(inf)


def test_layout_range():
    layout = get_domain("reacher").layout
    t = np.zeros(layout.shape, np.float32)
    t[5, layout.column("theta2")] = 3.005  # a soft-limit overshoot, as MuJoCo records it
    layout.validate(t)
    t[5, layout.column("theta2")] = 3.24  # full torque into the limit for a whole episode
    layout.validate(t)
    t[5, layout.column("theta2")] = 3.5
    with pytest.raises(InvalidInput, match=r"'theta2' is 3.5 rad at state 5; expected within \[-3.3, 3.3\]"):
        layout.validate(t)


def test_rate_bounds_name_the_rate_columns_and_their_limits():
    """The reacher's rates are columns 2 and 3 (theta1_dot, theta2_dot: its docstring's table), each bounded by
    its own larger |limit|; a custom layout with a gap between its rates gets a list; nav2d has none."""
    from nudge.layout import StateField, TrajectoryLayout

    reacher = get_domain("reacher").layout
    columns, bound = reacher.rate_bounds
    assert columns == slice(2, 4)
    assert bound.tolist() == [max(abs(reacher.fields[j].low), abs(reacher.fields[j].high)) for j in (2, 3)]
    gapped = TrajectoryLayout((StateField("a", "m", "", -2.0, 1.0), StateField("a_dot", "m/s", "", -5.0, 3.0, rate_of="a"),
                               StateField("b", "m", "", -1.0, 1.0), StateField("b_dot", "m/s", "", -0.5, 0.25, rate_of="b")),
                              length=3, dt=0.1)
    columns, bound = gapped.rate_bounds
    assert columns == [1, 3] and bound.tolist() == [5.0, 0.5]
    assert get_domain("nav2d").layout.rate_bounds == ([], None)
