"""An exported model directory (four ONNX graphs and a manifest) behind the interface the evaluations read.

The evaluations call a :class:`training.model.JointModel`'s four networks on torch tensors. A model that
was trained elsewhere exists only as its export (``artifacts/<domain>/``, what the service serves): this
wraps each graph in onnxruntime so the same evaluations score it, as served. The graph names and tensor
names come from the manifest (:mod:`nudge.manifest`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from nudge.manifest import FEEDBACK_DECODER, FEEDBACK_ENCODER, TRAJECTORY_DECODER, TRAJECTORY_ENCODER
from nudge.manifest import load as load_manifest


class _Graph:
    def __init__(self, directory: Path, spec):
        import onnxruntime as ort

        self.session = ort.InferenceSession(str(directory / spec.file), providers=["CPUExecutionProvider"])
        self.input, self.output = spec.inputs[0].name, spec.outputs[0].name

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        x = np.ascontiguousarray(x.detach().numpy() if isinstance(x, torch.Tensor) else x, np.float32)
        return torch.from_numpy(self.session.run([self.output], {self.input: x})[0])


class ServedModel:
    """The four graphs of ``directory`` as ``trajectory_encoder``, ``trajectory_decoder``,
    ``feedback_encoder`` and ``feedback_decoder`` (tensor in, tensor out), like a JointModel's."""

    def __init__(self, directory: Path):
        directory = Path(directory)
        self.manifest = load_manifest(directory, verify_files=False)
        g = self.manifest.graphs
        self.trajectory_encoder = _Graph(directory, g[TRAJECTORY_ENCODER])
        self.trajectory_decoder = _Graph(directory, g[TRAJECTORY_DECODER])
        self.feedback_encoder = _Graph(directory, g[FEEDBACK_ENCODER])
        self.feedback_decoder = _Graph(directory, g[FEEDBACK_DECODER])
