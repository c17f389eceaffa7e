"""The networks: the exported graphs' row-wise standardisation gives the per-field forms' values, bit for bit."""

import numpy as np
import onnx
import torch

from nudge import manifest as mf
from nudge.domains import get_domain
from training.export import export_graph, graph_modules
from training.model import JointModel, Standardizer
from training.plane import plane_path


def _model(domain_name: str) -> JointModel:
    d = get_domain(domain_name)
    rng = np.random.default_rng(0)
    standardizer = Standardizer(rng.standard_normal(d.layout.state_dim), 0.5 + rng.random(d.layout.state_dim))
    plane_standardizer = Standardizer(rng.standard_normal(2), 0.5 + rng.random(2))
    torch.manual_seed(0)
    return JointModel(d.layout, d.vocab, 32, standardizer, plane=plane_path(domain_name),
                      plane_standardizer=plane_standardizer).eval()


def test_row_forms_equal_the_per_field_forms():
    s = Standardizer(np.array([0.1, -2.0, 3.0, 0.5]), np.array([0.3, 1.5, 2.0, 0.01]))
    x = torch.randn(5, 51, 4) * 3
    assert torch.equal(s.normalize_rows(x, 51), s.normalize(x).flatten(1))
    z = torch.randn(5, 204)
    assert torch.equal(s.denormalize_rows(z, 51), s.denormalize(z.reshape(5, 51, 4)).flatten(1))


def test_decoder_output_equals_denormalized_standardized_output():
    model = _model("reacher")
    p = torch.randn(6, 32)
    with torch.no_grad():
        dec = model.trajectory_decoder
        assert torch.equal(dec(p), model.standardizer.denormalize(dec.standardized(p)))


def test_exported_trajectory_graphs_read_no_shape_at_run_time(tmp_path):
    """The length is static: the exported graph holds no Shape node to run on every call."""
    model = _model("reacher")
    manifest_graphs = mf.expected_graphs(model.layout, model.vocab, model.dim)
    for name in (mf.TRAJECTORY_ENCODER, mf.TRAJECTORY_DECODER):
        path = tmp_path / f"{name}.onnx"
        export_graph(graph_modules(model)[name], manifest_graphs[name], path)
        ops = {n.op_type for n in onnx.load(path).graph.node}
        assert "Shape" not in ops, (name, sorted(ops))


def test_exported_standardisation_broadcasts_whole_rows(tmp_path):
    """After onnxruntime's optimisation, no elementwise node of the trajectory graphs broadcasts a per-field
    (S,) or (2,) constant: that form ran a loop per state (35-110 µs per node on a batch of 64)."""
    import onnxruntime as ort

    from service.models import session_options

    model = _model("reacher")
    specs = mf.expected_graphs(model.layout, model.vocab, model.dim)
    for name in (mf.TRAJECTORY_ENCODER, mf.TRAJECTORY_DECODER):
        path, optimized = tmp_path / f"{name}.onnx", tmp_path / f"{name}.opt.onnx"
        export_graph(graph_modules(model)[name], specs[name], path)
        so = session_options()
        so.optimized_model_filepath = str(optimized)
        ort.InferenceSession(str(path), so, providers=["CPUExecutionProvider"])
        graph = onnx.load(optimized).graph
        dims = {i.name: list(i.dims) for i in graph.initializer}
        elementwise = [(n.op_type, dims[i]) for n in graph.node if n.op_type in ("Sub", "Div", "Mul", "Add")
                       for i in n.input if i in dims and len(dims[i]) == 1 and dims[i][0] > 1]
        assert elementwise and all(d[0] >= model.layout.length for _, d in elementwise), (name, elementwise)


def test_final_point_adds_a_linear_map_of_where_the_trajectory_ends(tmp_path):
    """With ``final_point`` the point is the MLP's plus W p_T: with the MLP's last layer zeroed, the point is
    W times the standardised final fingertip (by hand here), the same for two paths that end alike, in torch
    and in the exported graph."""
    import onnxruntime as ort

    from nudge.domains.reacher.spec import LINK0, LINK1

    d = get_domain("reacher")
    rng = np.random.default_rng(1)
    plane_std = Standardizer(np.array([0.02, -0.01]), np.array([0.1, 0.12]))
    torch.manual_seed(0)
    model = JointModel(d.layout, d.vocab, 32, Standardizer(np.zeros(4), np.ones(4)), plane=plane_path("reacher"),
                       plane_standardizer=plane_std, final_point=True).eval()
    last = model.trajectory_encoder.net[-1]
    with torch.no_grad():
        last.weight.zero_()
        last.bias.zero_()
    tau = rng.uniform(-1.5, 1.5, (3, *d.layout.shape)).astype(np.float32)
    tau[1, :-1] = rng.uniform(-1.5, 1.5, tau[1, :-1].shape)  # another path ...
    tau[1, -1] = tau[0, -1]  # ... to the same last state
    t1, t2 = tau[:, -1, d.layout.column("theta1")].astype(np.float64), tau[:, -1, d.layout.column("theta2")]
    tip = np.stack([LINK0 * np.cos(t1) + LINK1 * np.cos(t1 + t2), LINK0 * np.sin(t1) + LINK1 * np.sin(t1 + t2)], 1)
    expected = ((tip - [0.02, -0.01]) / [0.1, 0.12]) @ model.trajectory_encoder.final.weight.detach().numpy().T.astype(np.float64)
    with torch.no_grad():
        point = model.trajectory_encoder(torch.from_numpy(tau)).numpy()
    np.testing.assert_allclose(point, expected, atol=1e-5)
    np.testing.assert_allclose(point[0], point[1], atol=1e-6)
    spec = mf.expected_graphs(model.layout, model.vocab, model.dim)[mf.TRAJECTORY_ENCODER]
    path = tmp_path / "enc.onnx"
    export_graph(graph_modules(model)[mf.TRAJECTORY_ENCODER], spec, path)
    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    (served,) = session.run(None, {spec.inputs[0].name: tau})
    np.testing.assert_allclose(served, point, atol=1e-5)


def test_final_point_needs_the_plane_path():
    import pytest

    from training.config import TrainConfig

    d = get_domain("reacher")
    with pytest.raises(ValueError, match="final_point needs a plane path"):
        JointModel(d.layout, d.vocab, 32, Standardizer(np.zeros(4), np.ones(4)), final_point=True)
    with pytest.raises(ValueError, match="final_point is True with plane_features False"):
        TrainConfig(domain="reacher", final_point=True)
