"""Serving with and without the optional fused Adjust graph: the same answers, a model directory without it
still serves, and a fused graph that does not give the four graphs' answers stops the start."""

from __future__ import annotations

import shutil

import numpy as np
import onnx
import pytest

from nudge import manifest as mf
from nudge.errors import ArtifactError
from nudge.familiarity import FAMILIARITY, Calibration
from nudge.v1 import nudge_pb2 as pb
from service import models
from tests.support.rpc import array, example, stub, tensor
from tools import earlier_export
from training import fused


def _copy(artifacts, tmp_path):
    copy = tmp_path / "artifacts"
    for d in ("reacher", "nav2d"):
        shutil.copytree(artifacts / d, copy / d)
    return copy


def _without_fused(artifacts, tmp_path):
    """The export as one from before the fused graph: its file gone, its manifest re-written without it."""
    copy = _copy(artifacts, tmp_path)
    for d in ("reacher", "nav2d"):
        m = mf.load(copy / d)
        spec = m.optional_graphs.pop(mf.ADJUST_V2)
        (copy / d / spec.file).unlink()
        m.files.pop(spec.file)
        m.write(copy / d)
    return copy


def test_the_version_does_not_depend_on_the_optional_graphs(artifacts, tmp_path):
    # a build that does not know optional graphs hashes the same content, so it serves the export too
    m = mf.load(artifacts / "reacher")
    stated = m.model_version
    m.optional_graphs = {}
    assert m.model_version == stated


def test_a_directory_without_the_fused_graph_serves_the_same_answers(artifacts, tmp_path, start_server):
    plain = _without_fused(artifacts, tmp_path)
    assert all(s.adjust is None for s in models.load_all(plain).values())
    assert all(s.adjust is not None for s in models.load_all(artifacts).values())
    with_fused, without = start_server(artifacts), start_server(plain)
    for domain, text in (("reacher", "reach higher"), ("nav2d", "move 3 right")):
        x = example(domain)
        for decoding in (pb.DECODING_ANCHORED, pb.DECODING_PLAIN):
            req = pb.AdjustRequest(domain=domain, trajectory=tensor(x), feedback=text, decoding=decoding)
            a, b = stub(with_fused).Adjust(req, timeout=30), stub(without).Adjust(req, timeout=30)
            assert np.array_equal(array(a.point_before), array(b.point_before))
            assert np.array_equal(array(a.point_after), array(b.point_after))
            assert np.max(np.abs(array(a.trajectory) - array(b.trajectory))) < 1e-5
            assert a.familiarity.familiar == b.familiarity.familiar
            assert a.familiarity.nearest_distance == b.familiarity.nearest_distance
            assert a.familiarity.reconstruction_error == pytest.approx(b.familiarity.reconstruction_error, rel=1e-12)
        batch = pb.AdjustRequest(domain=domain, trajectory=tensor(np.stack([x, x, x])), feedback=text)
        a, b = stub(with_fused).Adjust(batch, timeout=30), stub(without).Adjust(batch, timeout=30)
        assert len(a.items) == len(b.items) == 3
        for i, j in zip(a.items, b.items):
            assert np.array_equal(array(i.point_before), array(j.point_before))
            assert np.max(np.abs(array(i.trajectory) - array(j.trajectory))) < 1e-5


def test_an_earlier_exports_fused_graph_serves_the_same_answers(artifacts, tmp_path, start_server):
    earlier = earlier_export.write(artifacts, tmp_path / "earlier")
    assert all(len(s.adjust.outputs["anchored"]) == 4 for s in models.load_all(earlier).values())
    assert all(len(s.adjust.outputs["anchored"]) == 5 for s in models.load_all(artifacts).values())
    now, before = start_server(artifacts), start_server(earlier)
    for domain, text in (("reacher", "reach higher"), ("nav2d", "move 3 right")):
        x = example(domain)
        for decoding in (pb.DECODING_ANCHORED, pb.DECODING_PLAIN):
            req = pb.AdjustRequest(domain=domain, trajectory=tensor(np.stack([x, x[::-1].copy()])), feedback=text,
                                   decoding=decoding)
            a, b = stub(now).Adjust(req, timeout=30), stub(before).Adjust(req, timeout=30)
            for i, j in zip(a.items, b.items):
                assert np.array_equal(array(i.trajectory), array(j.trajectory))
                # the cycle error's points: the graph's E_tau against the engine's own call
                assert i.familiarity.error_probability == pytest.approx(j.familiarity.error_probability, rel=1e-9)
                assert i.familiarity.error_flagged == j.familiarity.error_flagged


def test_a_fused_graph_that_gives_other_answers_stops_the_load(artifacts, tmp_path):
    copy = _copy(artifacts, tmp_path)
    d = copy / "reacher"
    m = mf.load(d)
    scale = Calibration.load(d / FAMILIARITY, state_dim=m.layout.state_dim, embedding_dim=m.embedding_dim).scale
    onnx.save(fused.build(d, m, scale * 1.5), str(d / m.optional_graphs[mf.ADJUST_V2].file))  # a stale calibration
    m.write(d)  # its sha256 listed: only the check against the four graphs can tell
    with pytest.raises(ArtifactError, match="does not give the four graphs' answers.*reconstruction_error"):
        models.load_domain(d)


def test_a_manifest_with_extra_files_and_an_unknown_optional_graph_still_loads(artifacts, tmp_path):
    # other exporters add files beside the manifest (a predictor's) and later builds other optional graphs
    copy = _copy(artifacts, tmp_path)
    d = copy / "reacher"
    (d / "extra.npz").write_bytes(b"not read by this build")
    m = mf.load(d)
    m.files["extra.npz"] = ""
    m.optional_graphs["later"] = mf.GraphSpec("extra.npz", (), ())
    m.write(d)
    assert mf.load(d).files["extra.npz"] == mf.sha256(d / "extra.npz")
    assert models.load_domain(d).adjust is not None


def test_adding_the_fused_graph_to_an_earlier_export_replaces_its_earlier_one(artifacts, tmp_path):
    earlier = earlier_export.write(artifacts, tmp_path / "earlier")
    d = earlier / "reacher"
    assert set(mf.load(d).optional_graphs) == {mf.ADJUST}
    fused.add_to_export(d)
    m = mf.load(d)
    assert set(m.optional_graphs) == {mf.ADJUST_V2} and "adjust.onnx" not in m.files
    assert not (d / "adjust.onnx").exists() and (d / "adjust_v2.onnx").exists()
    assert len(models.load_domain(d).adjust.outputs["anchored"]) == 5
