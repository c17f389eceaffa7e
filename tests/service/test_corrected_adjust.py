"""A verified unsized Adjust whose first decoding fails is corrected in execution, over a socket: the open
loop keeps the first decoding, the corrected answer says so and carries the first verdict, its own verdict
agrees with a judgement by hand from the answer's final positions, and a batch answers each item as a single
call would. (That the loop finds the move is shown on a model of known geometry: tests/nudge/
test_realization_correction.py; the session's tiny model is too weak to say.)"""

from __future__ import annotations

import math

import numpy as np
import pytest

from nudge.v1 import nudge_pb2 as pb
from tests.support.rpc import TIMEOUT, array, example, stub, tensor

WORDS = ("reach higher", "reach lower", "move left", "move right", "move up and to the left",
         "move down and to the right")
DIRECTION = {"reach higher": (0, 1), "reach lower": (0, -1), "move left": (-1, 0), "move right": (1, 0),
             "move up and to the left": (-1, 1), "move down and to the right": (1, -1)}


def adjust(server, trajectory, text, **kw):
    return stub(server).Adjust(pb.AdjustRequest(domain="reacher", trajectory=tensor(trajectory), feedback=text,
                                                verify=True, **kw), timeout=TIMEOUT)


def passes_by_hand(v, text) -> bool:
    """The unsized rule from the answer's own numbers: within 45° of the word's direction, at least 0.35 of
    its 5 cm step along it, tracked within 0.05 rad."""
    change = np.array([v.realized_final.x - v.original_final.x, v.realized_final.y - v.original_final.y])
    want = np.array(DIRECTION[text], float)
    want /= np.linalg.norm(want)
    along = float(change @ want)
    angle = math.degrees(math.acos(max(-1.0, min(1.0, along / np.linalg.norm(change))))) if change.any() else 180.0
    return angle <= 45.0 and along >= 0.35 * 0.05 and v.tracking_rmse <= 0.05


@pytest.mark.parametrize("which", ["before", "after"])
def test_a_failed_first_decoding_is_corrected_and_says_so(server, which):
    tau = example("reacher", which)
    for text in WORDS:
        first = adjust(server, tau, text, open_loop=True)
        assert not first.HasField("realization")
        r = adjust(server, tau, text)
        if first.verification.passed:  # nothing to correct: the same answer
            assert not r.HasField("realization")
            np.testing.assert_array_equal(array(r.trajectory), array(first.trajectory))
            continue
        z = r.realization
        assert z.corrected and z.first_verification == first.verification.summary
        assert z.iterations >= 1 and z.summary.startswith("the first decoding failed verification")
        # searched again from the reconstruction's point only when the search from the caller's failed
        assert z.reprojected == ("from the point of the behaviour's reconstruction" in z.summary)
        assert not (z.reprojected and not z.met)
        assert (z.asked.x, z.asked.y) == pytest.approx(tuple(5.0 * np.array(DIRECTION[text]) /
                                                             np.linalg.norm(DIRECTION[text])), abs=1e-9)
        assert r.verification.passed == passes_by_hand(r.verification, text) == z.met
        assert array(r.trajectory)[0].tolist() == tau[0].tolist()  # still from the caller's first state


def test_without_verify_nothing_is_corrected(server):
    r = stub(server).Adjust(pb.AdjustRequest(domain="reacher", trajectory=tensor(example()), feedback="move left"),
                            timeout=TIMEOUT)
    assert not r.HasField("realization") and not r.HasField("verification")


def test_a_batch_corrects_each_item_as_a_single_call_would(server):
    taus = np.stack([example("reacher", "before"), example("reacher", "after")])
    texts = ["move left", "reach higher"]
    r = stub(server).Adjust(pb.AdjustRequest(domain="reacher", trajectory=tensor(taus), feedbacks=texts, verify=True),
                            timeout=TIMEOUT)
    for item, tau, text in zip(r.items, taus, texts):
        single = adjust(server, tau, text)
        # the graphs run on a batch differ from one item's in the last float32 bits
        np.testing.assert_allclose(array(item.trajectory), array(single.trajectory), atol=1e-4)
        assert item.HasField("realization") == single.HasField("realization")
        assert item.verification.passed == single.verification.passed
    open_batch = stub(server).Adjust(pb.AdjustRequest(domain="reacher", trajectory=tensor(taus), feedbacks=texts,
                                                      verify=True, open_loop=True), timeout=TIMEOUT)
    assert not any(item.HasField("realization") for item in open_batch.items)
