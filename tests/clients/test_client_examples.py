"""The built-in example trajectories: valid for their domain, and files read back as written (that they are
up to date with the expert is tests/tools/test_make_examples.py)."""

import json

import numpy as np
import pytest

from clients.examples import TrajectoryFileError, example_trajectory, load_trajectory
from nudge.domains import DOMAINS


@pytest.mark.parametrize("name", sorted(DOMAINS))
def test_examples_fit_their_domain_and_differ_by_the_first_example(name):
    domain = DOMAINS[name]
    before, after = example_trajectory(name), example_trajectory(name, "after")
    domain.layout.validate(before)
    domain.layout.validate(after)
    change = domain.final_position(after) - domain.final_position(before)
    assert domain.label_of_displacement(change) == domain.parse(domain.examples[0])


def test_trajectory_files(tmp_path):
    a = example_trajectory("reacher")
    np.save(tmp_path / "a.npy", a)
    (tmp_path / "list.json").write_text(json.dumps(a.tolist()))
    (tmp_path / "obj.json").write_text(json.dumps({"trajectory": a.tolist()}))
    for f in ("a.npy", "list.json", "obj.json"):
        np.testing.assert_array_equal(load_trajectory(tmp_path / f), a)
    (tmp_path / "bad.json").write_text('{"states": []}')
    (tmp_path / "text.json").write_text('[["a", "b"]]')
    (tmp_path / "a.csv").write_text("1,2")
    for f, message in (("bad.json", "without a \"trajectory\" key"), ("text.json", "numeric"), ("a.csv", "neither"),
                       ("missing.npy", "does not exist")):
        with pytest.raises(TrajectoryFileError, match=message):
            load_trajectory(tmp_path / f)
