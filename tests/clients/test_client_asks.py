"""NudgeClient's structured asks against a real server process: ``ask=`` instead of text (an Ask, or
``(dx, dy)`` meaning sized), ``strict=``, the answers' asks, realizations and sized verdicts in the units
Info states, and the refusals made before anything is sent."""

from __future__ import annotations

import grpc
import numpy as np
import pytest

from clients import results as R
from clients.client import NudgeClient, NudgeClientError
from clients.examples import example_trajectory
from nudge.domains import DOMAINS
from tests.clients.test_client import no_protobuf
from tools.server_process import free_port


@pytest.fixture(scope="module")
def client(server):
    with NudgeClient(server.address, timeout=60.0) as c:
        yield c


@pytest.fixture(scope="module")
def info(client) -> R.Info:
    return client.info()


def test_info_states_the_domains_units_and_step_sizes(info):
    for name, domain in DOMAINS.items():
        d = info.domain(name)
        assert (d.display_unit, d.display_scale, d.plane_point) == \
            (domain.display_unit, domain.display_scale, domain.plane_point)
        assert d.whole_units == domain.sized_moves and len(d.step_sizes) > 0
        assert all(s.nominal > 0 and s.decoded_median > 0 for s in d.step_sizes)
    # a sized reacher ask is judged within a tolerance, a grid's exactly
    assert info.domain("reacher").length_tolerance(10.0) > 0 and info.domain("nav2d").length_tolerance(10.0) == 0


def test_a_sized_ask_as_a_pair_is_realized_and_judged_against_itself(client, info):
    scale = info.domain("reacher").display_scale
    r = client.adjust(example_trajectory("reacher"), ask=(-2.0, 1.0), verify=True)
    no_protobuf(r)
    assert r.reading.path == "ask" and r.reading.ask == R.Ask(-2.0, 1.0, True, 1.0)
    z, v = r.realization, r.verification
    assert z.asked == pytest.approx((-2.0, 1.0)) and z.iterations >= 1 and z.parts
    # the realization speaks display units, the verification plane units: the same change either way
    assert v.sized and v.asked_change == pytest.approx((-2.0 / scale, 1.0 / scale))
    assert z.realized == pytest.approx(tuple(np.asarray(v.realized_change) * scale), abs=1e-6)
    assert z.met == v.passed


def test_an_unsized_ask_steps_along_its_direction_at_the_stated_step(client, info):
    r = client.adjust(example_trajectory("reacher"), ask=R.Ask.direction(-1, 0, steps=0.5))
    left = next(s for s in info.domain("reacher").step_sizes if s.label_text == "move left")
    assert r.realization is None and r.text == "move left"
    assert r.reading.ask == R.Ask(-0.5 * left.nominal, 0.0, False, 0.5)


def test_describes_change_goes_back_into_adjust(client):
    before, after = example_trajectory("reacher", "before"), example_trajectory("reacher", "after")
    d = client.describe(before, after)
    assert d.change.sized and d.sized_text.endswith(f"by about {d.change.length:.1f} cm")
    again = client.adjust(before, ask=d.change)
    assert (again.reading.ask.dx, again.reading.ask.dy) == pytest.approx((d.change.dx, d.change.dy), abs=1e-4)


def test_extrapolate_asks_lambda_times_the_ask(client, info):
    scale = info.domain("reacher").display_scale
    r = client.extrapolate(example_trajectory("reacher"), ask=(1.0, 0.0), lambdas=[1.0, 2.0], verify=True)
    assert r.reading.ask == R.Ask(1.0, 0.0, True, 1.0)
    assert [s.verification.asked_change for s in r.steps] == [pytest.approx((1 / scale, 0.0)),
                                                              pytest.approx((2 / scale, 0.0))]


def test_a_grid_ask_beyond_the_walls_names_the_limit(client):
    tau = example_trajectory("nav2d")
    top = int(round((1.0 - float(tau[-1, 1])) * 30))  # cells from the final cell to the top wall
    r = client.adjust(tau, ask=(0, top + 5), domain="nav2d", verify=True)
    assert not r.realization.met and f"at most {top} cells up" in r.realization.limit
    assert r.realization.closest == (0.0, float(top)) and r.verification.limit
    with pytest.raises(NudgeClientError, match="whole cells") as e:
        client.adjust(tau, ask=(2.5, 0), domain="nav2d")
    assert e.value.code == grpc.StatusCode.INVALID_ARGUMENT


STRICT_CONFIDENCE = 0.9
"""Below it strict takes no reading that is not exact (nudge.text.reader)."""


@pytest.fixture(scope="module")
def text_client(text_artifacts, start_server):
    """A server that also reads free text with the sentence encoder (tests/conftest.py)."""
    with NudgeClient(start_server(text_artifacts).address, timeout=60.0) as c:
        yield c


def test_strict_takes_exact_readings_and_refuses_unsure_ones(text_client):
    tau = example_trajectory("reacher")
    texts = ("move 2 cm to the left", "go up", "could you lift it a little", "scoot over", "zorble it left")
    refused = []
    for text in texts:
        r = text_client.adjust(tau, text).reading
        for call in (lambda: text_client.adjust(tau, text, strict=True),
                     lambda: text_client.extrapolate(tau, text, lambdas=[1.0], strict=True)):
            try:
                taken = call().reading
            except NudgeClientError as e:
                # refused: never an exact reading, always naming what it was read as
                assert not r.exact and e.code == grpc.StatusCode.INVALID_ARGUMENT, text
                assert "strict reading refuses" in e.details and r.label_text in e.details
                refused.append(text)
                continue
            # taken: read as without strict, and never unsure and inexact at once
            assert taken.label_text == r.label_text and (r.exact or r.confidence >= STRICT_CONFIDENCE), text
    # the encoder reads "scoot over" as "move right", but not surely: strict is sent, and refuses it
    assert "scoot over" in refused, refused
    exact = text_client.adjust(tau, "move 2 cm to the left", strict=True).reading
    assert exact.exact and exact.ask == R.Ask(-2.0, 0.0, True, 1.0)


@pytest.mark.parametrize("feedback, ask, message", [
    ("move left", (1.0, 0.0), "not both"),
    (None, None, "feedback text .* or ask="),
    (None, (1.0,), "expected an Ask or \\(dx, dy\\)"),
    (None, "left", "expected an Ask or \\(dx, dy\\)"),
])
def test_bad_feedback_or_asks_are_refused_before_sending(feedback, ask, message):
    # nothing listens there: a refusal made before sending is a ValueError, not UNAVAILABLE
    with NudgeClient(f"127.0.0.1:{free_port()}", retries=0) as c:
        tau = example_trajectory("reacher")
        with pytest.raises(ValueError, match=message):
            c.adjust(tau, feedback, ask=ask)
        with pytest.raises(ValueError, match=message):
            c.extrapolate(tau, feedback, ask=ask, lambdas=[1.0])
