"""Export a trained model as the contract the service reads: four ONNX graphs, the optional fused Adjust
graph built from them (``training/fused.py``) and a manifest.

Graph interfaces (file, tensor names, shapes) come from :func:`nudge.manifest.expected_graphs`; the
leading ``batch`` dimension is dynamic. Standardisation is inside the trajectory graphs, and the feedback
decoder's graph outputs the per-group softmax probabilities. The manifest also fixes a 3-D PCA of the
embedding and stores the validation points projected with it (``validation_points.npy``).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import torch
from torch import nn

from nudge.domains import get_domain
from nudge.manifest import (ADJUST_V2, BATCH, CONTEXT_POINTS, FEEDBACK_DECODER, FEEDBACK_ENCODER, TRAJECTORY_DECODER,
                            TRAJECTORY_ENCODER, GraphSpec, Manifest, expected_graphs)
from nudge.error_prediction import ERROR_PREDICTOR
from nudge.familiarity import FAMILIARITY
from nudge.projection import project
from training import fused, projection
from training.evaluate import error_prediction
from training.evaluate.familiarity import calibrate
from training.model import JointModel

EXAMPLE_BATCH = 2
"""Batch size of the example input the exporter traces with (the exported dimension stays dynamic)."""
OPSET = 17


def graph_modules(model: JointModel) -> dict[str, nn.Module]:
    """The torch module behind each exported graph; each maps the graph's input to its output."""
    return {
        TRAJECTORY_ENCODER: model.trajectory_encoder,
        TRAJECTORY_DECODER: model.trajectory_decoder,
        FEEDBACK_ENCODER: model.feedback_encoder,
        FEEDBACK_DECODER: model.feedback_decoder,
    }


def example_input(spec: GraphSpec) -> torch.Tensor:
    (t,) = spec.inputs
    shape = tuple(EXAMPLE_BATCH if d == BATCH else d for d in t.shape)
    return torch.zeros(shape, dtype=torch.float32)


def export_graph(module: nn.Module, spec: GraphSpec, path: Path) -> None:
    (inp,), (out,) = spec.inputs, spec.outputs
    with warnings.catch_warnings():
        # the TorchScript exporter is deprecated in favour of dynamo; it is ~5x faster on these MLPs and
        # gives the same graph, so the pipeline keeps its time budget with it
        warnings.simplefilter("ignore")
        torch.onnx.export(module, (example_input(spec),), str(path), input_names=[inp.name],
                          output_names=[out.name], dynamic_axes={inp.name: {0: BATCH}, out.name: {0: BATCH}},
                          opset_version=OPSET, dynamo=False)


@torch.no_grad()
def context_points(model: JointModel, trajectories: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """E_tau of (n, length, S) validation trajectories -> the fixed 3-D view fitted to them (mean (dim,),
    components (3, dim)) and the points projected with it (n, 3), all float32."""
    points = model.trajectory_encoder(torch.from_numpy(np.asarray(trajectories, np.float32))).numpy()
    mean, comps = projection.fit(points)
    return mean, comps, project(points, mean, comps).astype(np.float32)


@torch.no_grad()
def export(model: JointModel, directory: Path, *, domain_name: str, training: dict, metrics: dict,
           train_trajectories: np.ndarray, validation_trajectories: np.ndarray, validation_pairs, seed: int = 0
           ) -> Path:
    """Write the four graphs, the fused Adjust graph, validation_points.npy, the familiarity calibration, the error predictor
    (fitted on the model's answers to ``validation_pairs``) and manifest.json into ``directory``; returns it."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    domain = get_domain(domain_name)
    model.eval()
    graphs = expected_graphs(domain.layout, domain.vocab, model.dim)
    for name, module in graph_modules(model).items():
        export_graph(module, graphs[name], directory / graphs[name].file)
    mean, comps, points3 = context_points(model, validation_trajectories)
    np.save(directory / CONTEXT_POINTS, points3)
    calibration, familiarity = calibrate(model, domain.name, train_trajectories, validation_trajectories, seed)
    calibration.save(directory / FAMILIARITY)
    predictor, familiarity["error_prediction"] = error_prediction.calibrate(
        error_prediction.answers(model, domain.name, calibration, validation_pairs, seed=seed), seed)
    predictor.save(directory / ERROR_PREDICTOR)
    manifest = Manifest(
        domain=domain.name, layout=domain.layout, vocab=domain.vocab, embedding_dim=model.dim, graphs=graphs,
        projection={"mean": mean.tolist(), "components": comps.tolist()},
        training=training, metrics=metrics, examples=list(domain.examples), familiarity=familiarity,
    )
    # the optional one-run Adjust, from the graphs just written (training/fused.py; checked against them)
    manifest.optional_graphs = {ADJUST_V2: fused.write(directory, manifest, calibration.scale)}
    manifest.write(directory)
    return directory
