"""The error prediction over a real server: Adjust and Describe answers carry P(wrong) and the flag at the
threshold of the shipped error_predictor.npz (read here with numpy alone), Encode and Extrapolate carry
none, a batch says what single calls say, Info states the manifest's calibration, and a model without a
readable predictor does not start."""

from __future__ import annotations

import json
import math
import shutil

import numpy as np
import pytest

from nudge import error_prediction as ep
from nudge import manifest as mf
from nudge.domains import get_domain
from nudge.v1 import nudge_pb2 as pb
from tests.service.test_startup import assert_fails_at_start, rehash, run_service
from tests.support.rpc import TIMEOUT, example, stub, tensor

DOMAINS = ("reacher", "nav2d")


def thresholds(artifacts, domain) -> dict[str, float]:
    with np.load(artifacts / domain / ep.ERROR_PREDICTOR) as f:
        return {k: float(f[f"{k}_threshold"]) for k in ep.KINDS}


def assert_predicted(f, kind: str, threshold: float):
    assert f.error_kind == kind
    assert 0.0 < f.error_probability < 1.0
    assert f.error_flagged == (f.error_probability > threshold)


@pytest.mark.parametrize("domain", DOMAINS)
def test_answers_carry_the_predicted_error(server, artifacts, domain):
    s, x, y = stub(server), example(domain), example(domain, "after")
    fb = get_domain(domain).examples[0]
    t = thresholds(artifacts, domain)
    a = s.Adjust(pb.AdjustRequest(domain=domain, trajectory=tensor(x), feedback=fb), timeout=TIMEOUT)
    assert_predicted(a.familiarity, "adjust", t["adjust"])
    d = s.Describe(pb.DescribeRequest(domain=domain, before=tensor(x), after=tensor(y)), timeout=TIMEOUT)
    assert_predicted(d.familiarity_before, "describe", t["describe"])
    # one answer, one prediction: both inputs carry it
    assert d.familiarity_after.error_probability == d.familiarity_before.error_probability
    assert d.familiarity_after.error_flagged == d.familiarity_before.error_flagged
    # nothing to be wrong about: no prediction
    e = s.Encode(pb.EncodeRequest(domain=domain, trajectory=tensor(x)), timeout=TIMEOUT)
    assert e.familiarity.error_kind == "" and e.familiarity.error_probability == 0.0
    r = s.Extrapolate(pb.ExtrapolateRequest(domain=domain, trajectory=tensor(x), feedback=fb, lambdas=[1.0]),
                      timeout=TIMEOUT)
    assert r.familiarity.error_kind == ""


def test_a_batch_predicts_what_single_calls_do(server):
    s, x, y = stub(server), example("reacher"), example("reacher", "after")
    fb = "reach higher"
    single = [s.Adjust(pb.AdjustRequest(trajectory=tensor(t), feedback=fb), timeout=TIMEOUT).familiarity
              for t in (x, y)]
    batch = s.Adjust(pb.AdjustRequest(trajectory=tensor(np.stack([x, y])), feedback=fb), timeout=TIMEOUT)
    got = [item.familiarity for item in batch.items]
    for a, b in zip(single, got):
        assert b.error_kind == "adjust" and b.error_probability == pytest.approx(a.error_probability, abs=1e-5)
    one = s.Describe(pb.DescribeRequest(before=tensor(x), after=tensor(y)), timeout=TIMEOUT)
    many = s.Describe(pb.DescribeRequest(before=tensor(np.stack([x, y])), after=tensor(np.stack([y, x]))),
                      timeout=TIMEOUT)
    assert many.items[0].familiarity_before.error_probability == pytest.approx(
        one.familiarity_before.error_probability, abs=1e-5)


def test_info_states_the_error_calibration(server, artifacts):
    info = stub(server).Info(pb.InfoRequest(), timeout=TIMEOUT)
    for d in info.domains:
        entry = json.loads((artifacts / d.name / mf.MANIFEST).read_text())["familiarity"]["error_prediction"]
        f = d.familiarity
        assert f.target_false_alarm_rate == ep.FALSE_ALARM_RATE == entry["false_alarm_target"]
        t = thresholds(artifacts, d.name)
        for kind in ep.KINDS:
            e = entry[kind]
            assert getattr(f, f"{kind}_error_threshold") == t[kind] == e["threshold"]
            for field, key in (("error_auroc", "auroc"), ("false_alarm_rate", "false_alarm_rate"),
                               ("flag_rate", "flag_rate")):
                got = getattr(f, f"{kind}_{field}")
                assert math.isnan(got) if e[key] is None else got == pytest.approx(e[key])
            # the calibration's false alarms are within the target (it was set on the same answers)
            if e["false_alarm_rate"] is not None:
                assert e["false_alarm_rate"] <= ep.FALSE_ALARM_RATE + 1e-12


def test_the_client_shows_the_prediction(server):
    from clients import NudgeClient

    with NudgeClient(server.address, timeout=TIMEOUT) as c:
        r = c.adjust(example("reacher"), "reach higher")
        assert r.familiarity.error_kind == "adjust" and 0 < r.familiarity.error_probability < 1
        e = c.encode_trajectory(example("reacher"))
        assert e.familiarity.error_kind == "" and math.isnan(e.familiarity.error_probability)
        cal = c.info().domain("reacher").familiarity
        assert cal.target_false_alarm_rate == ep.FALSE_ALARM_RATE
        assert 0 <= cal.adjust_false_alarm_rate <= ep.FALSE_ALARM_RATE or math.isnan(cal.adjust_false_alarm_rate)


@pytest.fixture
def copy_of(artifacts, tmp_path):
    out = tmp_path / "artifacts"
    shutil.copytree(artifacts, out)
    return out


def test_a_missing_predictor_stops_the_start(copy_of):
    (copy_of / "reacher" / ep.ERROR_PREDICTOR).unlink()
    assert_fails_at_start(run_service("--artifacts", str(copy_of)), ep.ERROR_PREDICTOR,
                          "listed in the manifest but missing")


def test_a_replaced_predictor_stops_the_start(copy_of):
    (copy_of / "nav2d" / ep.ERROR_PREDICTOR).write_bytes(b"not an npz")
    assert_fails_at_start(run_service("--artifacts", str(copy_of)), ep.ERROR_PREDICTOR, "does not match its sha256")
    rehash(copy_of / "nav2d", ep.ERROR_PREDICTOR)  # the hash vouches for it: the file itself is refused
    assert_fails_at_start(run_service("--artifacts", str(copy_of)), "is not a readable error predictor")
