"""The fused Adjust graph the export writes: the exported encoder's and decoder's values bit for bit, the
anchored change and the reconstruction error as computed here by hand from their definitions."""

from __future__ import annotations

import numpy as np
import onnx
import onnxruntime as ort
import pytest

from nudge import manifest as mf
from nudge.anchoring import RAMP_STEPS, SMOOTH_STEPS
from nudge.familiarity import FAMILIARITY, Calibration
from nudge.fused import answer_points, difference, probes, reference
from training import fused


def _session(path):
    so = ort.SessionOptions()
    so.intra_op_num_threads = 1
    return ort.InferenceSession(str(path), so, providers=["CPUExecutionProvider"])


def _anchored_by_hand(layout, tau, recon, moved):
    """tau + the smoothed, faded-in change per position field, its central-difference derivative per rate
    field (nudge.anchoring's definition, written out state by state)."""
    T, dt, half = layout.length, layout.dt, SMOOTH_STEPS // 2
    change = moved.astype(np.float64) - recon
    out = tau.astype(np.float64).copy()
    ramp = [min(t / RAMP_STEPS, 1.0) for t in range(T)]
    ramp = [10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5 for s in ramp]
    positions = {}
    for j, f in enumerate(layout.fields):
        if not f.rate_of:
            c = change[:, j]
            smooth = [sum(c[min(max(k, 0), T - 1)] for k in range(t - half, t + half + 1)) / SMOOTH_STEPS
                      for t in range(T)]
            positions[f.name] = np.array([ramp[t] * smooth[t] for t in range(T)])
    for j, f in enumerate(layout.fields):
        if f.rate_of:
            p = positions[f.rate_of]
            rate = [(p[min(t + 1, T - 1)] - p[max(t - 1, 0)]) / ((min(t + 1, T - 1) - max(t - 1, 0)) * dt)
                    for t in range(T)]
            rate[0] = 0.0
            out[:, j] += rate
        else:
            out[:, j] += positions[f.name]
    return out


@pytest.mark.parametrize("domain", ["reacher", "nav2d"])
def test_the_exported_fused_graph_gives_the_four_graphs_values(artifacts, domain):
    d = artifacts / domain
    m = mf.load(d)
    assert set(m.optional_graphs) == {mf.ADJUST_V2} and m.optional_graphs[mf.ADJUST_V2].file in m.files
    scale = Calibration.load(d / FAMILIARITY, state_dim=m.layout.state_dim, embedding_dim=m.embedding_dim).scale
    f, enc, dec = (_session(d / n) for n in ("adjust_v2.onnx", "trajectory_encoder.onnx", "trajectory_decoder.onnx"))
    for batch in (1, 3):
        x, v = probes(m.layout, m.embedding_dim, batch, seed=10 + batch)
        point, anchored, decoded, error, anchored_point, decoded_point = f.run(None, {"trajectory": x, "vector": v})
        z = enc.run(None, {"trajectory": x})[0]
        both = dec.run(None, {"point": np.concatenate([z, z + v])})[0]
        assert np.array_equal(point, z) and np.array_equal(decoded, both[batch:])
        # E_tau of both answers, as the exported encoder gives it on the same batch
        answers = enc.run(None, {"trajectory": np.concatenate([anchored, decoded])})[0]
        assert np.array_equal(anchored_point, answers[:batch]) and np.array_equal(decoded_point, answers[batch:])
        for i in range(batch):
            by_hand = _anchored_by_hand(m.layout, x[i], both[i], both[batch + i])
            assert np.max(np.abs(anchored[i] - by_hand)) < 1e-5
            mse = np.mean(((both[i].astype(np.float64) - x[i].astype(np.float64)) / scale.astype(np.float64)) ** 2)
            assert error.dtype == np.float64 and error[i] == pytest.approx(mse, rel=1e-12)


def test_a_fused_graph_built_with_the_wrong_scale_is_caught(artifacts, tmp_path):
    d = artifacts / "reacher"
    m = mf.load(d)
    scale = Calibration.load(d / FAMILIARITY, state_dim=m.layout.state_dim, embedding_dim=m.embedding_dim).scale
    wrong = tmp_path / "adjust_v2.onnx"
    onnx.save(fused.build(d, m, scale * 2), str(wrong))
    enc, dec, good, bad = (_session(p) for p in (d / "trajectory_encoder.onnx", d / "trajectory_decoder.onnx",
                                                  d / "adjust_v2.onnx", wrong))
    x, v = probes(m.layout, m.embedding_dim, 2)
    encode = lambda t: enc.run(None, {"trajectory": t})[0]  # noqa: E731
    expected = reference(encode, lambda p: dec.run(None, {"point": p})[0], m.layout, scale, x, v)
    names = [o.name for o in good.get_outputs()]
    right, wrong_out = (dict(zip(names, g.run(None, {"trajectory": x, "vector": v}))) for g in (good, bad))
    assert difference(right, {**expected, **answer_points(encode, right)}) is None
    problem = difference(wrong_out, {**expected, **answer_points(encode, wrong_out)})
    assert problem is not None and "reconstruction_error" in problem
    # a graph whose answer points are not the encoder's is caught too
    off = {**right, "decoded_point": right["decoded_point"] + np.float32(1e-3)}
    problem = difference(off, {**expected, **answer_points(encode, right)})
    assert problem == "decoded_point is not the four graphs' bit for bit"
    assert difference({k: right[k] for k in names[:4]}, {**expected, **answer_points(encode, right)}) == \
        "anchored_point is missing"
