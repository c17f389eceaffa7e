"""The exported networks of one domain as onnxruntime sessions, checked against the manifest.

Loading verifies the manifest and every file's sha256 (:func:`nudge.manifest.load`), then opens the four
graphs and checks each one's real ONNX input and output names, shapes and element types against the
manifest's interface: a mismatch is an :class:`ArtifactError` at start, never a wrong answer later. The
recordings' embedding context (the manifest's projection and the validation points) is read and checked
here too, so a bad one stops the start rather than a recording, and so is the familiarity calibration.
The optional fused Adjust graph, when the manifest lists it, is opened and checked against the four graphs
(:mod:`service.fused`). Sessions are opened once and shared by all threads (``InferenceSession.run`` is thread-safe).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import onnxruntime as ort

from nudge import manifest as mf
from nudge.text import manifest as tm
from nudge.error_prediction import ERROR_PREDICTOR, ErrorPredictor
from nudge.familiarity import FAMILIARITY, Calibration
from nudge.domains import DOMAINS, Domain, get_domain
from nudge.errors import ArtifactError
from service.fused import FusedAdjust
from service.recording.context import EmbeddingContext


def session_options() -> ort.SessionOptions:
    """Tuned for tiny graphs on few cores: one thread per run (worker processes give the parallelism, and
    thread hand-offs would cost more than these graphs compute), no spinning."""
    so = ort.SessionOptions()
    so.intra_op_num_threads = 1
    so.inter_op_num_threads = 1
    so.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
    so.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL
    so.add_session_config_entry("session.intra_op.allow_spinning", "0")
    so.add_session_config_entry("session.inter_op.allow_spinning", "0")
    so.log_severity_level = 3
    return so


def open_session(path: Path, spec: mf.GraphSpec, options: ort.SessionOptions,
                 sha256: str | None = None) -> ort.InferenceSession:
    """The graph at ``path`` as a session whose inputs and outputs are ``spec``'s. ``sha256``: the manifest's
    digest of the file; the bytes loaded are the bytes checked (a file swapped after the manifest's check
    would otherwise load unchecked)."""
    try:
        model = Path(path).read_bytes()
    except OSError as e:
        raise ArtifactError(f"{path} cannot be read: {e}") from None
    if sha256 is not None and hashlib.sha256(model).hexdigest() != sha256:
        raise ArtifactError(f"{path} does not match its sha256 in the manifest (corrupt or replaced)")
    try:
        session = ort.InferenceSession(model, sess_options=options, providers=["CPUExecutionProvider"])
    except Exception as e:  # onnxruntime raises its own classes for unreadable or invalid models
        raise ArtifactError(f"{path} is not a loadable ONNX model: {str(e).splitlines()[0]}") from None
    check_interface(path, "input", session.get_inputs(), spec.inputs)
    check_interface(path, "output", session.get_outputs(), spec.outputs)
    return session


class Graph:
    """One ONNX graph with one input and one output, called with a batch."""

    def __init__(self, path: Path, spec: mf.GraphSpec, options: ort.SessionOptions, sha256: str | None = None):
        """``sha256``: the manifest's digest of the file (:func:`open_session`)."""
        self.session = open_session(path, spec, options, sha256)
        self.input = spec.inputs[0].name
        self.outputs = [spec.outputs[0].name]
        # made once: without it onnxruntime builds default run options on every call (~7 µs of a ~17 µs run)
        self.run_options = ort.RunOptions()

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return self.session.run(self.outputs, {self.input: x}, self.run_options)[0]


def check_interface(path: Path, kind: str, actual, expected: tuple[mf.TensorSpec, ...]) -> None:
    got = [(a.name, tuple(a.shape), a.type) for a in actual]
    want = [(e.name, e.shape, f"tensor({'float' if e.dtype == 'float32' else e.dtype})") for e in expected]
    ok = len(got) == len(want) and all(
        g[0] == w[0] and g[2] == w[2] and len(g[1]) == len(w[1])
        and all(_dim_ok(gd, wd) for gd, wd in zip(g[1], w[1]))
        for g, w in zip(got, want))
    if not ok:
        raise ArtifactError(f"{path} has {kind}s {got}; the manifest expects {want} "
                            f"({mf.BATCH!r} = a dynamic dimension); re-export the model")


def _dim_ok(actual, expected) -> bool:
    if expected == mf.BATCH:
        return not isinstance(actual, int)  # any symbolic or unknown dimension
    return actual == expected


@dataclass
class DomainModel:
    # the domain's contract (layout, vocabulary, grammar)
    domain: Domain
    # the verified manifest
    manifest: mf.Manifest
    # where the artifact files are
    directory: Path
    # sha256 of manifest.json, reported by Info
    manifest_sha256: str
    trajectory_encoder: Graph
    trajectory_decoder: Graph
    feedback_encoder: Graph
    feedback_decoder: Graph
    # the manifest's 3-D projection and the validation points, checked against embedding_dim: for recordings
    context: EmbeddingContext
    # how familiar an input is (nudge.familiarity), checked against the layout and embedding_dim
    familiarity: Calibration
    # P(an answer is wrong) from its features (nudge.error_prediction)
    error_predictor: ErrorPredictor
    # the optional fused Adjust graph (service.fused), checked against the graphs above; None: not exported
    adjust: FusedAdjust | None = None


def load_domain(directory: Path, options: ort.SessionOptions | None = None) -> DomainModel:
    directory = Path(directory)
    m = mf.load(directory, verify_version=False)
    options = options or session_options()
    graphs = {name: Graph(directory / spec.file, spec, options, m.files[spec.file]) for name, spec in m.graphs.items()}
    model = DomainModel(domain=get_domain(m.domain), manifest=m, directory=directory,
                        manifest_sha256=mf.sha256(directory / mf.MANIFEST),
                        context=EmbeddingContext.from_artifacts(m, directory),
                        familiarity=Calibration.load(directory / FAMILIARITY, state_dim=m.layout.state_dim,
                                                     embedding_dim=m.embedding_dim),
                        error_predictor=ErrorPredictor.load(directory / ERROR_PREDICTOR), **graphs)
    # the newest fused Adjust graph the export has (nudge.manifest.FUSED_ADJUST)
    spec = next((m.optional_graphs[name] for name in mf.FUSED_ADJUST if name in m.optional_graphs), None)
    if spec is not None:
        model.adjust = FusedAdjust(directory / spec.file, spec, options, m.files[spec.file])
        model.adjust.check(model.trajectory_encoder, model.trajectory_decoder, m.layout, m.embedding_dim,
                           model.familiarity.scale)
    # last: a file or projection that is wrong in itself is named as such, before the edit that made it so
    mf.check_version(m, directory)
    return model


def load_all(artifacts: Path) -> dict[str, DomainModel]:
    """Every domain exported under ``artifacts/<domain>/``; at least one must be there."""
    artifacts = Path(artifacts)
    if not artifacts.is_dir():
        raise ArtifactError(f"artifacts directory {artifacts} does not exist; run the training pipeline first (see README)")
    # a directory counts when it holds a manifest or is named for a domain (then a missing manifest is an error)
    # the sentence encoder's directory (artifacts/text/) is no domain: nudge.text.encoder loads it
    dirs = sorted(p for p in artifacts.iterdir() if p.is_dir() and p.name != tm.DIRECTORY
                  and ((p / mf.MANIFEST).exists() or p.name in DOMAINS))
    if not dirs:
        raise ArtifactError(f"{artifacts} holds no per-domain directories (e.g. {artifacts}/reacher/manifest.json); "
                            "run the training pipeline first (see README)")
    models = {}
    for d in dirs:
        model = load_domain(d)
        if model.manifest.domain != d.name:
            raise ArtifactError(f"{d} holds an export for domain {model.manifest.domain!r}; expected {d.name!r}")
        models[d.name] = model
    return models
