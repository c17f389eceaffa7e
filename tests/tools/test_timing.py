"""tools.timing's interleaving: no call follows itself, within a round or across two, and every call takes every
place in a round equally often."""

from __future__ import annotations

from collections import Counter

import pytest

from tools.timing import rounds_order, sequential


@pytest.mark.parametrize("k", [1, 2, 3, 5, 13])
def test_no_name_follows_itself_and_places_are_shared_alike(k):
    names = [f"n{j}" for j in range(k)]
    flat = [name for i in range(4 * k) for name in rounds_order(names, i)]
    assert len(flat) == 4 * k * k
    if k > 1:
        assert all(a != b for a, b in zip(flat, flat[1:]))
    if k > 2:
        for place in range(k):
            assert Counter(rounds_order(names, i)[place] for i in range(4 * k)) == {n: 4 for n in names}


def test_sequential_times_each_call_once_a_round_in_that_order():
    seen = []
    calls = {name: (lambda n: lambda: seen.append(n))(name) for name in "abcd"}
    out = sequential(calls, 3)
    assert {k: len(v) for k, v in out.items()} == {k: 3 for k in "abcd"}
    assert "".join(seen) == "abcd" + "bcda" + "cdab"
