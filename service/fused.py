"""The optional fused Adjust graph as an onnxruntime session, checked at load against the four graphs.

An export that lists ``adjust`` among its ``optional_graphs`` (``training/fused.py``) gets one
:class:`FusedAdjust` per domain; the engine runs it for an Adjust instead of E_tau, D_tau, the anchoring
product and the reconstruction error. Loading runs :func:`nudge.fused.mismatch` with the server's own
session options: a fused graph that does not give the four graphs' answers (a stale or edited file) stops
the start with an :class:`ArtifactError`, never a different answer later. An export without it is served
by the four graphs alone.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import onnxruntime as ort

from nudge import manifest as mf
from nudge.errors import ArtifactError
from nudge.fused import mismatch


class FusedAdjust:
    """(trajectories (B, T, S), feedback vectors (B, D)) -> z (B, D), anchored and plain decodings (B, T, S)
    and the reconstruction errors (B,) float64, in one run."""

    def __init__(self, path: Path, spec: mf.GraphSpec, options: ort.SessionOptions, sha256: str | None = None):
        try:
            model = Path(path).read_bytes()
        except OSError as e:
            raise ArtifactError(f"{path} cannot be read: {e}") from None
        if sha256 is not None and hashlib.sha256(model).hexdigest() != sha256:
            raise ArtifactError(f"{path} does not match its sha256 in the manifest (corrupt or replaced)")
        try:
            self.session = ort.InferenceSession(model, sess_options=options, providers=["CPUExecutionProvider"])
        except Exception as e:  # onnxruntime raises its own classes for unreadable or invalid models
            raise ArtifactError(f"{path} is not a loadable ONNX model: {str(e).splitlines()[0]}") from None
        from service.models import check_interface

        check_interface(path, "input", self.session.get_inputs(), spec.inputs)
        check_interface(path, "output", self.session.get_outputs(), spec.outputs)
        self.path = Path(path)
        self.trajectory, self.vector = (t.name for t in spec.inputs)
        point, anchored, decoded, error = (t.name for t in spec.outputs)
        # what each decoding reads: the outputs asked for by name, the others not copied out
        self.outputs = {"anchored": [point, anchored, error], "plain": [point, decoded, error]}
        self.names = [t.name for t in spec.outputs]
        self.run_options = ort.RunOptions()

    def __call__(self, trajectories: np.ndarray, vectors: np.ndarray, decoding: str
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """-> z, the decoding's trajectories, the reconstruction errors."""
        point, adjusted, error = self.session.run(self.outputs[decoding],
                                                  {self.trajectory: trajectories, self.vector: vectors},
                                                  self.run_options)
        return point, adjusted, error

    def all_outputs(self, trajectories: np.ndarray, vectors: np.ndarray) -> dict:
        return dict(zip(self.names, self.session.run(None, {self.trajectory: trajectories, self.vector: vectors})))

    def check(self, encoder, decoder, layout, embedding_dim: int, scale: np.ndarray) -> None:
        """ArtifactError unless this graph gives what ``encoder``, ``decoder`` and numpy give
        (:func:`nudge.fused.mismatch`)."""
        problem = mismatch(self.all_outputs, encoder, decoder, layout, embedding_dim, scale)
        if problem is not None:
            raise ArtifactError(f"{self.path}: the fused {mf.ADJUST} graph does not give the four graphs' answers "
                                f"{problem}; re-export it (python -m training.fused {self.path.parent})")
