"""The optional fused Adjust graph as an onnxruntime session, checked at load against the four graphs.

An export that lists ``adjust_v2`` (or, exported before it, ``adjust``) among its ``optional_graphs``
(``training/fused.py``, ``nudge.manifest.FUSED_ADJUST``) gets one
:class:`FusedAdjust` per domain; the engine runs it for an Adjust instead of E_tau, D_tau, the anchoring
product, the reconstruction error and (from a graph exported since it has them) the error predictor's E_tau of
the answer. Loading runs :func:`nudge.fused.mismatch` with the server's own
session options: a fused graph that does not give the four graphs' answers (a stale or edited file) stops
the start with an :class:`ArtifactError`, never a different answer later. An export without it is served
by the four graphs alone.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import onnxruntime as ort

from nudge import manifest as mf
from nudge.errors import ArtifactError
from nudge.fused import mismatch


class FusedAdjust:
    """(trajectories (B, T, S), feedback vectors (B, D)) -> z (B, D), anchored and plain decodings (B, T, S),
    the reconstruction errors (B,) float64 and E_tau of the answer (B, D), in one run. A graph exported before
    it computed E_tau of its answers (``adjust``, four outputs: ``nudge.manifest.FUSED_ADJUST``) gives None for that
    last."""

    def __init__(self, path: Path, spec: mf.GraphSpec, options: ort.SessionOptions, sha256: str | None = None):
        """``sha256``: the manifest's digest of the file (:func:`service.models.open_session`)."""
        from service.models import open_session  # which imports this module

        self.session = open_session(path, spec, options, sha256)
        self.path = Path(path)
        self.trajectory, self.vector = (t.name for t in spec.inputs)
        point, anchored, decoded, error, *answer_points = (t.name for t in spec.outputs)
        # what each decoding reads: the outputs asked for by name (D_tau(z + v) both times: the error
        # predictor measures the anchoring's correction against it), with E_tau of that decoding's answer
        self.outputs = {"anchored": [point, anchored, decoded, error], "plain": [point, decoded, decoded, error]}
        if answer_points:
            self.outputs["anchored"].append(answer_points[0])
            self.outputs["plain"].append(answer_points[1])
        self.names = [t.name for t in spec.outputs]
        self.run_options = ort.RunOptions()

    def __call__(self, trajectories: np.ndarray, vectors: np.ndarray, decoding: str
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
        """-> z, the decoding's trajectories, D_tau(z + v), the reconstruction errors, E_tau of the decoding's
        trajectories (None from a graph without it)."""
        point, adjusted, decoded, error, *answer_point = self.session.run(
            self.outputs[decoding], {self.trajectory: trajectories, self.vector: vectors}, self.run_options)
        return point, adjusted, decoded, error, (answer_point[0] if answer_point else None)

    def all_outputs(self, trajectories: np.ndarray, vectors: np.ndarray) -> dict:
        return dict(zip(self.names, self.session.run(None, {self.trajectory: trajectories, self.vector: vectors})))

    def check(self, encoder, decoder, layout, embedding_dim: int, scale: np.ndarray) -> None:
        """ArtifactError unless this graph gives what ``encoder``, ``decoder`` and numpy give
        (:func:`nudge.fused.mismatch`)."""
        problem = mismatch(self.all_outputs, encoder, decoder, layout, embedding_dim, scale)
        if problem is not None:
            raise ArtifactError(f"{self.path}: the fused Adjust graph does not give the four graphs' answers "
                                f"{problem}; re-export it (python -m training.fused {self.path.parent})")
