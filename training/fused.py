"""The optional fused Adjust graph: E_tau, D_tau on z and z + v, anchoring and the familiarity
reconstruction error in one ONNX graph, built from an export's own graphs.

    python -m training.fused artifacts/reacher artifacts/nav2d     # add it to existing exports

A served Adjust ran two onnxruntime calls and ~20 numpy calls between them (concatenate, the anchoring
product, the error's casts, subtraction, division, mean); each numpy or onnxruntime call costs a server far
more than its arithmetic when it finds the core's caches cold (docs/scale.md). Here the same nodes run in
one call:

    point    = E_tau(trajectory)                                   the exported encoder's nodes, unchanged
    recon, decoded = split(D_tau(concat(point, point + vector)))   the exported decoder's nodes, unchanged
    anchored = trajectory + reshape(flatten(decoded - recon) @ A)  A = nudge.anchoring.operator(layout).flat
    reconstruction_error = mean(((f64(recon) - f64(trajectory)) / scale)^2)   scale: the calibration's
    anchored_point, decoded_point = split(E_tau(concat(anchored, decoded)))   the encoder's nodes again

The encoder's and decoder's nodes are copied with their weights, so ``point``, D_tau(z) and ``decoded`` are
the four graphs' own values bit for bit (:mod:`nudge.fused` checks it at export, :func:`check`, and at
every server start, ``service/fused.py``); so are E_tau of the two answers, the error predictor's cycle
error (the encoder's nodes a second time, reading the same weights). ``anchored`` is the same product in
another BLAS (onnxruntime's, not numpy's): equal on batches, within float32 rounding of the change on one
trajectory; the error is the same float64 arithmetic summed in another order (a relative 1e-15). The four
graphs stay: an export without this one serves the same answers.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import onnx
from onnx import TensorProto, compose, helper, numpy_helper

from nudge import manifest as mf
from nudge.anchoring import operator
from nudge.familiarity import FAMILIARITY, Calibration
from nudge.fused import mismatch

ENC, DEC, CYCLE = "enc/", "dec/", "cycle/"
"""Prefixes of the copied encoder's and decoder's node, initializer and value names, and of the encoder's
second copy (on the answers), whose nodes read the first copy's initializers."""


def second_copy(nodes, initializers: set[str], source: str, reads: str) -> list[onnx.NodeProto]:
    """The encoder's ``nodes`` (prefixed ENC) again, reading ``reads`` where they read ``source`` and the
    same ``initializers``; every other value and node name prefixed CYCLE instead of ENC."""
    def renamed(name: str) -> str:
        if name == source:
            return reads
        if name in initializers or not name.startswith(ENC):
            return name
        return CYCLE + name[len(ENC):]

    out = []
    for node in nodes:
        copy = onnx.NodeProto()
        copy.CopyFrom(node)
        copy.input[:] = [renamed(i) for i in node.input]
        copy.output[:] = [renamed(o) for o in node.output]
        copy.name = CYCLE + node.name[len(ENC):] if node.name.startswith(ENC) else CYCLE + node.name
        out.append(copy)
    return out


def build(directory: Path, m: mf.Manifest, scale: np.ndarray) -> onnx.ModelProto:
    """The fused graph of the export in ``directory`` (its manifest ``m``, the calibration's ``scale``)."""
    directory = Path(directory)
    spec = mf.optional_graphs(m.layout, m.embedding_dim)[mf.ADJUST_V2]
    enc_spec, dec_spec = m.graphs[mf.TRAJECTORY_ENCODER], m.graphs[mf.TRAJECTORY_DECODER]
    enc = compose.add_prefix(onnx.load(directory / enc_spec.file), ENC)
    dec = compose.add_prefix(onnx.load(directory / dec_spec.file), DEC)
    traj_in, vector_in = (t.name for t in spec.inputs)
    point_out, anchored_out, decoded_out, error_out, anchored_point_out, decoded_point_out = (
        t.name for t in spec.outputs)
    z = ENC + enc_spec.outputs[0].name
    # the copies read the fused graph's input and the stacked points instead of their own inputs
    rename = {ENC + enc_spec.inputs[0].name: traj_in, DEC + dec_spec.inputs[0].name: "both"}
    for node in [*enc.graph.node, *dec.graph.node]:
        node.input[:] = [rename.get(i, i) for i in node.input]
    T, S = m.layout.length, m.layout.state_dim
    constants = [numpy_helper.from_array(operator(m.layout).flat, "anchor/A"),
                 numpy_helper.from_array(np.array([-1, T * S], np.int64), "anchor/flat"),
                 numpy_helper.from_array(np.array([-1, T, S], np.int64), "anchor/shape"),
                 numpy_helper.from_array(np.asarray(scale, np.float64), "familiarity/scale")]
    n = helper.make_node
    nodes = [*enc.graph.node,
             n("Add", [z, vector_in], ["after"]),
             # [z; z + v] in the order the engine stacks them: D_tau runs on the same batch as before
             n("Concat", [z, "after"], ["both"], axis=0),
             *dec.graph.node,
             n("Split", [DEC + dec_spec.outputs[0].name], ["recon", decoded_out], axis=0),
             n("Sub", [decoded_out, "recon"], ["change"]),
             n("Reshape", ["change", "anchor/flat"], ["change_flat"]),
             n("MatMul", ["change_flat", "anchor/A"], ["anchored_flat"]),
             n("Reshape", ["anchored_flat", "anchor/shape"], ["anchored_change"]),
             n("Add", [traj_in, "anchored_change"], [anchored_out]),
             n("Cast", ["recon"], ["recon64"], to=TensorProto.DOUBLE),
             n("Cast", [traj_in], ["trajectory64"], to=TensorProto.DOUBLE),
             n("Sub", ["recon64", "trajectory64"], ["error"]),
             n("Div", ["error", "familiarity/scale"], ["standardised"]),
             n("Mul", ["standardised", "standardised"], ["squared"]),
             n("ReduceMean", ["squared"], [error_out], axes=[1, 2], keepdims=0),
             n("Identity", [z], [point_out]),
             # E_tau of both answers in one batch: the cycle error of whichever decoding the call asked for
             n("Concat", [anchored_out, decoded_out], ["answers"], axis=0),
             *second_copy(enc.graph.node, {i.name for i in enc.graph.initializer}, traj_in, "answers"),
             n("Split", [CYCLE + enc_spec.outputs[0].name], [anchored_point_out, decoded_point_out], axis=0)]
    types = {"float32": TensorProto.FLOAT, "double": TensorProto.DOUBLE}

    def value(t: mf.TensorSpec):
        return helper.make_tensor_value_info(t.name, types[t.dtype], list(t.shape))

    graph = helper.make_graph(nodes, mf.ADJUST_V2, [value(t) for t in spec.inputs], [value(t) for t in spec.outputs],
                              [*enc.graph.initializer, *dec.graph.initializer, *constants])
    model = helper.make_model(graph, opset_imports=enc.opset_import, ir_version=enc.ir_version)
    onnx.checker.check_model(model)
    return model


def check(directory: Path, m: mf.Manifest, scale: np.ndarray) -> None:
    """Run the written fused graph and the four graphs on probes (one trajectory and a batch) with the
    server's session options; raise ValueError naming the first difference."""
    import onnxruntime as ort

    options = ort.SessionOptions()  # as service.models.session_options (the server checks again with its own)
    options.intra_op_num_threads = options.inter_op_num_threads = 1
    options.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL

    def session(name: str):
        return ort.InferenceSession(str(Path(directory) / name), options, providers=["CPUExecutionProvider"])

    spec = mf.optional_graphs(m.layout, m.embedding_dim)[mf.ADJUST_V2]
    fused, enc, dec = (session(f) for f in (spec.file, m.graphs[mf.TRAJECTORY_ENCODER].file,
                                            m.graphs[mf.TRAJECTORY_DECODER].file))
    problem = mismatch(lambda x, v: dict(zip([t.name for t in spec.outputs],
                                             fused.run(None, {spec.inputs[0].name: x, spec.inputs[1].name: v}))),
                       lambda t: enc.run(None, {enc.get_inputs()[0].name: t})[0],
                       lambda p: dec.run(None, {dec.get_inputs()[0].name: p})[0], m.layout, m.embedding_dim, scale)
    if problem is not None:
        raise ValueError(f"{directory}: the fused {mf.ADJUST_V2} graph {problem}")


def write(directory: Path, m: mf.Manifest, scale: np.ndarray) -> mf.GraphSpec:
    """Build, write and check the fused graph beside the export's graphs; -> its spec for the manifest."""
    spec = mf.optional_graphs(m.layout, m.embedding_dim)[mf.ADJUST_V2]
    onnx.save(build(directory, m, scale), str(Path(directory) / spec.file))
    check(directory, m, scale)
    return spec


def add_to_export(directory: Path) -> Path:
    """An existing export gets the fused graph and a manifest that lists it (a new model_version: the served
    files changed); a fused graph of the earlier interface (``adjust``) is replaced; every other file stays as it
    was."""
    directory = Path(directory)
    m = mf.load(directory)
    scale = Calibration.load(directory / FAMILIARITY, state_dim=m.layout.state_dim,
                             embedding_dim=m.embedding_dim).scale
    m.optional_graphs = {**m.optional_graphs, mf.ADJUST_V2: write(directory, m, scale)}
    earlier = m.optional_graphs.pop(mf.ADJUST, None)  # one fused graph per export: the earlier one goes
    if earlier is not None:
        m.files.pop(earlier.file, None)
        (directory / earlier.file).unlink(missing_ok=True)
    return m.write(directory)


def main(argv: list[str] | None = None) -> int:
    dirs = sys.argv[1:] if argv is None else argv
    if not dirs:
        print("usage: python -m training.fused EXPORT_DIR [EXPORT_DIR ...]  (e.g. artifacts/reacher)", file=sys.stderr)
        return 2
    for d in dirs:
        print(f"{add_to_export(Path(d))}: {mf.ADJUST_V2} graph added and checked")
    return 0


if __name__ == "__main__":
    sys.exit(main())
