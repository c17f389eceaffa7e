"""Familiarity over a real server: every response's numbers are the documented measures of the artifacts'
own calibration and graphs (computed here from first principles, with onnxruntime for the graphs and
numpy for the rest), Info states the calibration, and the client, its summary and the CLI say so (the CLI
warns about a foreign trajectory)."""

from __future__ import annotations

import contextlib
import io
import json

import numpy as np
import pytest

from nudge import familiarity as fam
from nudge.domains import get_domain
from nudge.v1 import nudge_pb2 as pb
from tests.support.rpc import TIMEOUT, array, example, stub, tensor

DOMAINS = ("reacher", "nav2d")


@pytest.fixture(scope="module")
def models(artifacts):
    from service.models import load_domain

    return {d: load_domain(artifacts / d) for d in DOMAINS}


@pytest.fixture(scope="module")
def calibrations(artifacts):
    """Each domain's calibration arrays as shipped (``familiarity.npz``), read with numpy alone."""
    out = {}
    for d in DOMAINS:
        with np.load(artifacts / d / fam.FAMILIARITY) as f:
            out[d] = {k: f[k].astype(np.float64) for k in f.files}
    return out


def percentile(reference, value):
    """Share of the reference below the value, ties counted half, by counting."""
    reference = np.asarray(reference)
    return 100.0 * (np.count_nonzero(reference < value) + 0.5 * np.count_nonzero(reference == value)) / len(reference)


def expected(models, calibrations, domain, tau) -> fam.Familiarity:
    """The documented measures from first principles (nudge.familiarity's docstring), not its code: the mean
    squared standardised reconstruction error of the artifacts' own graphs, the brute-force distance to the
    nearest training point, the domain's consistency; each against the reference by counting, and
    unfamiliar when any exceeds the reference's threshold percentile."""
    m, c = models[domain], calibrations[domain]
    tau = np.asarray(tau, np.float32)[None]
    z = m.trajectory_encoder(tau)
    rec = np.mean(((m.trajectory_decoder(z)[0].astype(np.float64) - tau[0]) / c["scale"]) ** 2)
    near = np.sqrt(((c["points"] - z[0].astype(np.float64)) ** 2).sum(axis=1)).min()
    cons = float(get_domain(domain).consistency(tau)[0])
    pct = float(c["threshold_percentile"])
    familiar = all(v <= np.percentile(c[k], pct) for k, v in
                   (("reconstruction", rec), ("nearest", near), ("consistency", cons)))
    return fam.Familiarity(float(rec), percentile(c["reconstruction"], rec), float(near),
                           percentile(c["nearest"], near), familiar, cons, percentile(c["consistency"], cons))


def assert_same(got, want: fam.Familiarity):
    assert got.reconstruction_error == pytest.approx(want.reconstruction_error, rel=1e-5, abs=1e-5)
    assert got.nearest_distance == pytest.approx(want.nearest_distance, rel=1e-4, abs=1e-4)
    assert got.consistency_error == pytest.approx(want.consistency_error, rel=1e-5, abs=1e-6)
    assert got.reconstruction_percentile == pytest.approx(want.reconstruction_percentile, abs=1e-5)
    assert got.nearest_percentile == pytest.approx(want.nearest_percentile, abs=1e-5)
    assert got.consistency_percentile == pytest.approx(want.consistency_percentile, abs=1e-5)
    assert got.familiar == want.familiar


def _other(domain):
    return example(domain, "after")


@pytest.mark.parametrize("domain", DOMAINS)
def test_every_response_carries_the_calibrated_familiarity(server, models, calibrations, domain):
    s, x, y = stub(server), example(domain), _other(domain)
    fb = get_domain(domain).examples[0]
    want_x, want_y = expected(models, calibrations, domain, x), expected(models, calibrations, domain, y)
    r = s.Encode(pb.EncodeRequest(domain=domain, trajectory=tensor(x)), timeout=TIMEOUT)
    assert r.HasField("familiarity")
    assert_same(r.familiarity, want_x)
    r = s.Encode(pb.EncodeRequest(domain=domain, feedback=fb), timeout=TIMEOUT)
    assert not r.HasField("familiarity")  # feedback has no familiarity
    r = s.Adjust(pb.AdjustRequest(domain=domain, trajectory=tensor(x), feedback=fb), timeout=TIMEOUT)
    assert_same(r.familiarity, want_x)
    r = s.Adjust(pb.AdjustRequest(domain=domain, trajectory=tensor(y), feedback=fb, decoding=pb.DECODING_PLAIN),
                 timeout=TIMEOUT)
    assert_same(r.familiarity, want_y)
    r = s.Describe(pb.DescribeRequest(domain=domain, before=tensor(x), after=tensor(y)), timeout=TIMEOUT)
    assert_same(r.familiarity_before, want_x)
    assert_same(r.familiarity_after, want_y)
    r = s.Extrapolate(pb.ExtrapolateRequest(domain=domain, trajectory=tensor(y), feedback=fb, lambdas=[0.0, 2.0]),
                      timeout=TIMEOUT)
    assert_same(r.familiarity, want_y)


def test_info_states_the_calibration(server, artifacts, calibrations):
    info = stub(server).Info(pb.InfoRequest(), timeout=TIMEOUT)
    assert sorted(d.name for d in info.domains) == sorted(DOMAINS)
    for d in info.domains:
        entry = json.loads((artifacts / d.name / "manifest.json").read_text())["familiarity"]
        f = d.familiarity
        assert f.threshold_percentile == fam.THRESHOLD_PERCENTILE == entry["threshold_percentile"]
        assert f.reconstruction_threshold == pytest.approx(entry["reconstruction_threshold"], rel=1e-12)
        assert f.nearest_threshold == pytest.approx(entry["nearest_threshold"], rel=1e-12)
        # the manifest's raw thresholds are those of the calibration file it ships with
        c = calibrations[d.name]
        assert f.reconstruction_threshold == pytest.approx(np.percentile(c["reconstruction"], f.threshold_percentile),
                                                           rel=1e-9)
        assert f.nearest_threshold == pytest.approx(np.percentile(c["nearest"], f.threshold_percentile), rel=1e-9)
        assert f.consistency_threshold == pytest.approx(entry["consistency_threshold"], rel=1e-12)
        assert f.consistency_threshold == pytest.approx(np.percentile(c["consistency"], f.threshold_percentile),
                                                        rel=1e-9)
        rates = entry["flag_rates"]
        assert f.validation_flag_rate == pytest.approx(rates["validation_held_out"]["flagged"])
        assert f.random_actions_flag_rate == pytest.approx(rates["random_actions"]["flagged"])
        if rates["wrong_layout"]["flagged"] is None:
            assert np.isnan(f.wrong_layout_flag_rate)
        else:
            assert f.wrong_layout_flag_rate == pytest.approx(rates["wrong_layout"]["flagged"])


def test_client_returns_familiarity(server, models, calibrations):
    from clients import NudgeClient

    x = example("reacher")
    want = expected(models, calibrations, "reacher", x)
    with NudgeClient(server.address, timeout=TIMEOUT) as c:
        r = c.adjust(x, "reach higher")
        assert isinstance(r.familiarity, fam.Familiarity)
        assert_same(r.familiarity, want)
        assert r.decoding == "anchored"
        assert c.adjust(x, "reach higher", decoding="plain").decoding == "plain"
        assert_same(c.encode_trajectory(x).familiarity, want)
        assert c.encode_feedback("reach higher").familiarity is None
        d = c.describe(x, x)
        assert_same(d.familiarity_before, want)
        assert_same(d.familiarity_after, want)
        e = c.extrapolate(x, "move right", lambdas=[1.0])
        assert_same(e.familiarity, want)
        cal = c.info().domain("reacher").familiarity
        assert cal is not None and cal.threshold_percentile == fam.THRESHOLD_PERCENTILE


def test_summary_warns_about_an_unfamiliar_input():
    from clients.summary import familiarity_row

    bad = fam.Familiarity(12.0, 100.0, 3.0, 50.0, False)
    rows = familiarity_row(bad, "trajectory")
    assert len(rows) == 1 and rows[0][0] == "WARNING"
    assert "trajectory" in rows[0][1] and "100th" in rows[0][1]
    good = fam.Familiarity(0.1, 40.0, 0.2, 30.0, True)
    rows = familiarity_row(good, "trajectory")
    assert len(rows) == 1 and rows[0][0] == "familiarity" and "WARNING" not in rows[0][1]
    assert familiarity_row(None) == []


def _foreign_candidates(models, calibrations):
    """Clearly foreign reacher trajectories, those the model flags first."""
    from training.evaluate.familiarity import random_actions, wrong_layout

    layout = get_domain("reacher").layout
    wrong = wrong_layout("reacher", np.stack([example("reacher"), _other("reacher")]))
    rand = random_actions("reacher", 6, np.random.default_rng(0))
    out = []
    for t in list(wrong) + list(rand):
        layout.validate(t)
        f = expected(models, calibrations, "reacher", t)
        out.append((f.familiar, t))
    return [t for familiar, t in out if not familiar], out


def _cli(*args):
    from clients.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(list(args))
        except SystemExit as e:
            code = e.code
    return code, out.getvalue(), err.getvalue()


def test_cli_warns_about_a_foreign_trajectory(server, models, calibrations, tmp_path):
    foreign, scored = _foreign_candidates(models, calibrations)
    assert foreign, (f"the tiny model calls all {len(scored)} foreign candidates (wrong layout, random actions) "
                     f"familiar: the familiarity flag cannot tell them from its validation behaviour")
    path = tmp_path / "foreign.npy"
    np.save(path, foreign[0])
    code, out, err = _cli("adjust", "--target", server.address, "--feedback", "reach higher", "--trajectory",
                          str(path), "--no-verify", "--no-record")
    assert code == 0, err
    warning = [line for line in out.splitlines() if line.startswith("WARNING")]
    assert len(warning) == 1, out
    assert "unlike the behaviour this model was trained on" in warning[0]


def test_cli_warns_exactly_when_the_model_finds_the_trajectory_unfamiliar(server, models, calibrations, tmp_path):
    x = example("reacher")
    f = expected(models, calibrations, "reacher", x)
    path = tmp_path / "example.npy"
    np.save(path, x)
    code, out, err = _cli("adjust", "--target", server.address, "--feedback", "move right", "--trajectory",
                          str(path), "--no-verify", "--no-record")
    assert code == 0, err
    assert any(line.startswith("WARNING") for line in out.splitlines()) == (not f.familiar), out
    assert any(line.startswith("familiarity") for line in out.splitlines()) == f.familiar, out
