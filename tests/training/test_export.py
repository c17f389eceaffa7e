"""The export: ONNX graphs match the torch networks, the manifest loads, corruption is caught."""

import json

import numpy as np
import onnxruntime as ort
import pytest
import torch

from nudge.errors import ArtifactError
from nudge.manifest import CONTEXT_POINTS, MANIFEST, load
from training import presets
from training.export import graph_modules
from training.pipeline import data_for, train_and_export


@pytest.fixture(scope="module", params=["nav2d", "reacher"])
def exported(request, tmp_path_factory):
    cfg = presets.config("tiny", request.param, "grouped", progress=False)
    data = data_for(cfg)
    out = tmp_path_factory.mktemp(request.param)
    result = train_and_export(cfg, out, data)
    return result, data, out


def _inputs(name, manifest, model, data, rng):
    """A random and a real input batch for a graph."""
    spec = manifest.graphs[name].inputs[0]
    shape = (7,) + tuple(spec.shape[1:])
    random = rng.standard_normal(shape).astype(np.float32)
    _, val = data
    trajectories = val.trajectories[val.first[:7]]
    words = model.vocab.bag_of_words(val.labels[:7])
    with torch.no_grad():
        points = model.trajectory_encoder(torch.from_numpy(trajectories)).numpy()
        vectors = (model.trajectory_encoder(torch.from_numpy(val.trajectories[val.second[:7]])).numpy() - points)
    real = {"trajectory_encoder": trajectories, "trajectory_decoder": points, "feedback_encoder": words,
            "feedback_decoder": vectors}[name]
    if name == "trajectory_encoder":
        random = random * model.standardizer.std.numpy() + model.standardizer.mean.numpy()
    return random, real.astype(np.float32)


def test_onnx_matches_torch_on_random_and_real_inputs(exported):
    result, data, out = exported
    manifest = load(out)
    rng = np.random.default_rng(0)
    for name, module in graph_modules(result.model).items():
        spec = manifest.graphs[name]
        session = ort.InferenceSession(str(out / spec.file), providers=["CPUExecutionProvider"])
        assert [i.name for i in session.get_inputs()] == [spec.inputs[0].name]
        assert [o.name for o in session.get_outputs()] == [spec.outputs[0].name]
        for x in _inputs(name, manifest, result.model, data, rng):
            (got,) = session.run(None, {spec.inputs[0].name: x})
            with torch.no_grad():
                want = module(torch.from_numpy(x)).numpy()
            assert got.shape == want.shape == (7,) + tuple(spec.outputs[0].shape[1:])
            assert np.abs(got - want).max() <= 1e-5, name


def test_batch_dimension_is_dynamic(exported):
    _, _, out = exported
    manifest = load(out)
    spec = manifest.graphs["feedback_encoder"]
    session = ort.InferenceSession(str(out / spec.file), providers=["CPUExecutionProvider"])
    for b in (1, 3, 64):
        (y,) = session.run(None, {spec.inputs[0].name: np.zeros((b, manifest.vocab.size), np.float32)})
        assert y.shape == (b, manifest.embedding_dim)


def test_manifest_loads_with_metrics_projection_and_points(exported):
    result, data, out = exported
    m = load(out)
    assert m.metrics["val_loss"] == pytest.approx(result.metrics["val_loss"])
    for key in ("val_pred_mse", "val_desc_ce", "val_desc_accuracy"):
        assert key in m.metrics
    assert m.training["config"]["domain"] == m.domain
    assert np.asarray(m.projection["mean"]).shape == (m.embedding_dim,)
    comps = np.asarray(m.projection["components"])
    assert comps.shape == (3, m.embedding_dim)
    np.testing.assert_allclose(comps @ comps.T, np.eye(3), atol=1e-5)
    points = np.load(out / CONTEXT_POINTS)
    assert points.dtype == np.float32 and points.shape == (len(data[1].used_trajectories()), 3)


def test_corrupt_or_missing_files_are_caught(exported, tmp_path):
    _, _, out = exported
    import shutil
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    onnx_file = copy / "trajectory_decoder.onnx"
    original = onnx_file.read_bytes()
    data = bytearray(original)
    data[len(data) // 2] ^= 0xFF
    onnx_file.write_bytes(bytes(data))
    with pytest.raises(ArtifactError, match="trajectory_decoder.onnx does not match its sha256"):
        load(copy)
    onnx_file.write_bytes(original)  # else the corrupt graph, checked first, would raise for the missing file too
    (copy / CONTEXT_POINTS).unlink()
    with pytest.raises(ArtifactError, match=f"{CONTEXT_POINTS} is listed in the manifest but missing"):
        load(copy)
    manifest = json.loads((copy / MANIFEST).read_text())
    manifest["schema_version"] = 99
    (copy / MANIFEST).write_text(json.dumps(manifest))
    with pytest.raises(ArtifactError, match="schema_version"):
        load(copy)
