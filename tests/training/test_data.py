"""Pairs: labels from actual final positions, round trips through each domain's grammar, the split."""

import numpy as np
import pytest

from nudge.domains import get_domain
from nudge.domains.reacher.spec import DIRECTIONS
from training.data import make_pairs, split


@pytest.fixture(scope="module", params=[("nav2d", "paper"), ("nav2d", "grouped"), ("reacher", "paper"),
                                        ("reacher", "grouped")], ids=lambda p: "-".join(p))
def pairs(request):
    domain, protocol = request.param
    return domain, protocol, make_pairs(domain, protocol, 60, np.random.default_rng(0), group_size=5, progress=False)


def test_labels_round_trip_through_the_grammar(pairs):
    name, _, p = pairs
    domain = get_domain(name)
    for label in {tuple(int(k) for k in row) for row in p.labels}:
        assert domain.parse(domain.render(label)) == label


def test_labels_describe_the_actual_final_positions(pairs):
    name, _, p = pairs
    domain = get_domain(name)
    final = domain.final_position(p.trajectories)
    for i in range(len(p)):
        moved = final[p.second[i]] - final[p.first[i]]
        assert tuple(p.labels[i]) == domain.label_of_displacement(moved)


def test_pairs_share_their_start(pairs):
    _, _, p = pairs
    np.testing.assert_allclose(p.trajectories[p.first, 0], p.trajectories[p.second, 0], atol=1e-6)


def test_pair_counts(pairs):
    name, protocol, p = pairs
    if protocol == "paper":
        assert len(p) == 30 and len(np.unique(p.group)) == 30
    elif name == "nav2d":
        assert len(p) == 12 * (5 * 4 + 1)  # 12 groups of 5, every ordered pair of distinct ones, one self pair
    else:
        assert len(p) == (60 // (DIRECTIONS + 1)) * (2 * DIRECTIONS + 1)  # 16 fixed-step pairs + 1 self pair


def test_reacher_grouped_moves_are_the_eight_directions():
    p = make_pairs("reacher", "grouped", 27, np.random.default_rng(1), progress=False)
    # centre -> neighbour pairs are the ones leaving the centre for another episode; each group's 8 must
    # name 8 different changes, but a neighbour past the arm's reach may end where another one does, and a
    # centre inside the fold radius (~2 cm from the base) is reached at the arm's nearest point, off centre
    distinct = []
    for g in np.unique(p.group):
        mine = p.group == g
        centre = p.first[mine].min()
        out = mine & (p.first == centre) & (p.second != centre)
        assert out.sum() == DIRECTIONS
        distinct.append(len({tuple(row) for row in p.labels[out]}))
    assert min(distinct) >= 3 and sum(d >= 6 for d in distinct) >= len(distinct) - 1, distinct


def test_each_group_compares_one_behaviour_with_itself(pairs):
    name, protocol, p = pairs
    same = p.first == p.second
    if protocol == "paper":
        assert not same.any()
        return
    assert same.sum() == len(np.unique(p.group))
    stay = get_domain(name).label_of_displacement(np.zeros(2))
    assert {tuple(row) for row in p.labels[same]} == {stay}


def test_split_is_by_group_and_seeded(pairs):
    _, _, p = pairs
    train, val = split(p, 0.25, np.random.default_rng(3))
    assert len(train) + len(val) == len(p)
    assert not set(train.group) & set(val.group)
    again, _ = split(p, 0.25, np.random.default_rng(3))
    np.testing.assert_array_equal(train.first, again.first)


def test_generated_trajectories_the_layout_refuses_are_dropped_with_their_pairs():
    from nudge.domains import get_domain
    from training.data.pairs import without_invalid

    layout = get_domain("reacher").layout
    states = np.zeros((4, *layout.shape), np.float32)
    states[1, 10, layout.column("theta2")] = 3.306  # past the elbow's accepted ±3.3 rad
    states[3, 5, 0] = np.nan
    first, second = np.array([0, 0, 2, 1]), np.array([1, 2, 0, 3])
    group, kind = np.array([7, 7, 8, 9]), np.array([0, 1, 1, 0])
    s, f, sc, g, k = without_invalid(layout, states, first, second, group, kind)
    # pairs (0, 2) and (2, 0) survive; trajectories 0 and 2 become 0 and 1
    assert len(s) == 2 and f.tolist() == [0, 1] and sc.tolist() == [1, 0]
    assert g.tolist() == [7, 8] and k.tolist() == [1, 1]
    layout.validate(s, batched=True)
    same = without_invalid(layout, states[[0, 2]], np.array([0]), np.array([1]), np.array([7]), np.array([0]))
    assert same[0] is not None and np.array_equal(same[0], states[[0, 2]])
