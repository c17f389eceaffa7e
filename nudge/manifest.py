"""The artifact manifest: everything the service needs to know about an exported model, beside the ONNX
files in one directory per domain (``artifacts/<domain>/manifest.json``).

The four graphs and their tensor names are fixed here, once; training writes them, the service checks
them. Trajectories enter and leave the graphs in physical units, shape ``(batch, length, state_dim)``:
normalization is baked into the graphs and is stated nowhere else.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

from nudge.domains import Domain, get_domain
from nudge.error_prediction import ERROR_PREDICTOR
from nudge.errors import ArtifactError
from nudge.familiarity import FAMILIARITY
from nudge.layout import TrajectoryLayout
from nudge.vocab import Vocabulary

SCHEMA_VERSION = 2
"""2: adds ``familiarity`` (and its file, ``nudge.familiarity.FAMILIARITY``)."""
MANIFEST = "manifest.json"
CONTEXT_POINTS = "validation_points.npy"
"""Validation-set embedding points projected to 3-D, float32 (n, 3): static context for recordings."""
BATCH = "batch"
"""The name of the dynamic leading dimension of every graph input and output."""

TRAJECTORY_ENCODER = "trajectory_encoder"
TRAJECTORY_DECODER = "trajectory_decoder"
FEEDBACK_ENCODER = "feedback_encoder"
FEEDBACK_DECODER = "feedback_decoder"
GRAPH_NAMES = (TRAJECTORY_ENCODER, TRAJECTORY_DECODER, FEEDBACK_ENCODER, FEEDBACK_DECODER)
ADJUST = "adjust"
"""The optional fused graph of one Adjust (:func:`optional_graphs`) as exported before it gave E_tau of its
answers: a server still uses it when an export has no :data:`ADJUST_V2`."""
ADJUST_V2 = "adjust_v2"
"""The optional fused graph of one Adjust that also gives E_tau of its answers: what exports carry now. Under a
name of its own, so that a server build that knows only :data:`ADJUST` skips it (optional graphs it does not
know are not read) and serves such an export with the four graphs, instead of refusing it."""
FUSED_ADJUST = (ADJUST_V2, ADJUST)
"""The fused Adjust graphs a server looks for, in this order; it serves the first one an export has, else the
four graphs."""


@dataclass(frozen=True)
class TensorSpec:
    # the ONNX input or output name
    name: str
    # dimensions; BATCH marks the dynamic one
    shape: tuple
    # element type
    dtype: str = "float32"


@dataclass(frozen=True)
class GraphSpec:
    # file name inside the artifact directory
    file: str
    # the graph's inputs (one, except in an optional graph)
    inputs: tuple[TensorSpec, ...]
    # the graph's outputs (one, except in an optional graph)
    outputs: tuple[TensorSpec, ...]


def expected_graphs(layout: TrajectoryLayout, vocab: Vocabulary, embedding_dim: int) -> dict[str, GraphSpec]:
    """The four graphs' interfaces for a domain: the one definition both training and serving use."""
    traj = TensorSpec("trajectory", (BATCH, layout.length, layout.state_dim))
    point = TensorSpec("point", (BATCH, embedding_dim))
    words = TensorSpec("words", (BATCH, vocab.size))
    vector = TensorSpec("vector", (BATCH, embedding_dim))
    probs = TensorSpec("probabilities", (BATCH, vocab.size))
    return {
        TRAJECTORY_ENCODER: GraphSpec(f"{TRAJECTORY_ENCODER}.onnx", (traj,), (point,)),
        TRAJECTORY_DECODER: GraphSpec(f"{TRAJECTORY_DECODER}.onnx", (point,), (traj,)),
        FEEDBACK_ENCODER: GraphSpec(f"{FEEDBACK_ENCODER}.onnx", (words,), (vector,)),
        FEEDBACK_DECODER: GraphSpec(f"{FEEDBACK_DECODER}.onnx", (vector,), (probs,)),
    }


def optional_graphs(layout: TrajectoryLayout, embedding_dim: int) -> dict[str, GraphSpec]:
    """Graphs an export may add beside the four, by name, with their interfaces. ``adjust_v2``: one Adjust in
    one run, z = E_tau(trajectory), D_tau on z and z + vector in one batch, the anchored change
    (:mod:`nudge.anchoring`), the familiarity reconstruction error (:mod:`nudge.familiarity`, float64) and
    E_tau of both answers, anchored and plain (the error predictor's cycle error); every output the four
    graphs and numpy give, from one onnxruntime call instead of three and ~20 numpy calls
    (``training/fused.py`` builds it from the exported graphs). ``adjust``: the same without E_tau of the
    answers, as exported before (the engine then calls E_tau itself)."""
    traj = (BATCH, layout.length, layout.state_dim)
    inputs = (TensorSpec("trajectory", traj), TensorSpec("vector", (BATCH, embedding_dim)))
    outputs = (TensorSpec("point", (BATCH, embedding_dim)), TensorSpec("anchored", traj),
               TensorSpec("decoded", traj), TensorSpec("reconstruction_error", (BATCH,), "double"))
    answers = (TensorSpec("anchored_point", (BATCH, embedding_dim)),
               TensorSpec("decoded_point", (BATCH, embedding_dim)))
    return {ADJUST_V2: GraphSpec(f"{ADJUST_V2}.onnx", inputs, outputs + answers),
            ADJUST: GraphSpec(f"{ADJUST}.onnx", inputs, outputs)}


@dataclass
class Manifest:
    # domain name, one of nudge.domains.DOMAINS
    domain: str
    # the trajectory layout the graphs were trained on
    layout: TrajectoryLayout
    # the feedback vocabulary the graphs were trained on
    vocab: Vocabulary
    # dimension of points and feedback vectors
    embedding_dim: int
    # the four graphs by name
    graphs: dict[str, GraphSpec]
    # {"mean": [D], "components": [[D] x 3]}: fixed 3-D view of the embedding for recordings
    projection: dict
    # the training config, as run
    training: dict
    # validation metrics of the exported checkpoint
    metrics: dict
    # feedback a person might send
    examples: list[str] = field(default_factory=list)
    # how unfamiliar inputs are flagged (nudge.familiarity): threshold, the raw thresholds and the measured
    # flag rates on held-out validation and on foreign behaviour; its ``error_prediction`` entry: the error
    # predictor's calibration (training.evaluate.error_prediction.calibrate)
    familiarity: dict = field(default_factory=dict)
    # sha256 of every file the service reads: the four graphs, CONTEXT_POINTS, FAMILIARITY and
    # ERROR_PREDICTOR (not the training .rrd)
    files: dict[str, str] = field(default_factory=dict)
    # manifest format version
    schema_version: int = SCHEMA_VERSION
    # where normalization lives (here only to say so)
    normalization: str = "inside the graphs: trajectories enter and leave in the layout's physical units"
    # graphs beside the four that a server uses when present (:func:`optional_graphs`), by name; an
    # export without them serves the same answers
    optional_graphs: dict[str, GraphSpec] = field(default_factory=dict)

    @property
    def model_version(self) -> str:
        """A short id derived from everything served: the whole manifest (metrics, thresholds, projection,
        ...) and through its ``files`` the sha256 of every graph and data file (each one is required and
        checked at load), so no served byte can change under the same version; :func:`load` refuses a file
        whose stated version is not this one."""
        canonical = json.dumps(self.content(), sort_keys=True, separators=(",", ":"))
        return f"{self.domain}-{hashlib.sha256(canonical.encode()).hexdigest()[:12]}"

    def to_json(self) -> dict:
        # optional graphs stay out of the version: their files' sha256 are in ``files`` (so in the version)
        # and their interfaces are this build's, checked at load; a build that does not know them computes
        # the same version from the same file and serves the export with the four graphs
        optional = {k: asdict(g) for k, g in self.optional_graphs.items()}
        return {"model_version": self.model_version, **self.content(),
                **({"optional_graphs": optional} if optional else {})}

    def content(self) -> dict:
        """The manifest's fields without the version derived from them."""
        return {
            "schema_version": self.schema_version,
            "domain": self.domain,
            "layout": self.layout.to_json(),
            "vocabulary": self.vocab.to_json(),
            "examples": list(self.examples),
            "embedding_dim": self.embedding_dim,
            "graphs": {k: asdict(g) for k, g in self.graphs.items()},
            "normalization": self.normalization,
            "projection": self.projection,
            "training": self.training,
            "metrics": self.metrics,
            "familiarity": self.familiarity,
            "files": self.files,
        }

    def write(self, directory: Path) -> Path:
        """Hash every file the manifest names and write ``manifest.json``."""
        directory = Path(directory)
        names = [g.file for g in self.graphs.values()] + [CONTEXT_POINTS, FAMILIARITY, ERROR_PREDICTOR]
        names += [g.file for g in self.optional_graphs.values()]
        # and every file already listed (a manifest re-written beside files other exporters added keeps them)
        names += [n for n in self.files if n not in names]
        self.files = {n: sha256(directory / n) for n in names}
        path = directory / MANIFEST
        path.write_text(json.dumps(self.to_json(), indent=2) + "\n")
        return path


def sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def read_json(directory: Path, name: str, schema_version: int, remedy: str) -> tuple[Path, dict]:
    """``directory/name`` as a dict of this build's ``schema_version`` -> (its path, the dict); else
    ArtifactError saying what is wrong (and ``remedy`` when it is missing)."""
    path = Path(directory) / name
    if not path.is_file():
        raise ArtifactError(f"no {name} in {directory}; {remedy}")
    try:
        d = json.loads(path.read_text())
    except (OSError, ValueError) as e:
        raise ArtifactError(f"{path} is not valid JSON: {e}") from None
    if not isinstance(d, dict) or d.get("schema_version") != schema_version:
        found = d.get("schema_version") if isinstance(d, dict) else None
        raise ArtifactError(f"{path} has schema_version {found!r}; this build reads {schema_version}")
    return path, d


def load(directory: Path, *, verify_files: bool = True, verify_version: bool = True) -> Manifest:
    """Read and check ``directory/manifest.json``; raises :class:`ArtifactError` saying what is wrong.
    ``verify_version=False``: the caller checks the stated version itself (:func:`check_version`) once its
    own, more specific checks of the files have run."""
    directory = Path(directory)
    path, d = read_json(directory, MANIFEST, SCHEMA_VERSION, "run the training pipeline first (see README)")
    try:
        m = Manifest(
            domain=d["domain"],
            layout=TrajectoryLayout.from_json(d["layout"]),
            vocab=Vocabulary.from_json(d["vocabulary"]),
            embedding_dim=int(d["embedding_dim"]),
            graphs={k: graph_spec(g) for k, g in d["graphs"].items()},
            projection=d["projection"],
            training=d.get("training", {}),
            metrics=d.get("metrics", {}),
            examples=d.get("examples", []),
            familiarity=d["familiarity"],
            files=d["files"],
            optional_graphs={k: graph_spec(g) for k, g in d.get("optional_graphs", {}).items()},
        )
    except (KeyError, TypeError, ValueError) as e:
        raise ArtifactError(f"{path} is missing or has a malformed field: {e!r}") from None
    f = m.familiarity
    need = ("threshold_percentile", "reconstruction_threshold", "nearest_threshold", "consistency_threshold")
    if not isinstance(f, dict) or not all(isinstance(f.get(k), (int, float)) for k in need):
        raise ArtifactError(f"{path}: familiarity is {f!r}; expected an object with numeric {', '.join(need)}; "
                            "re-export the model")
    e = f.get("error_prediction")
    if not isinstance(e, dict) or not all(isinstance(e.get(k), dict) and isinstance(e[k].get("threshold"), (int, float))
                                          for k in ("describe", "adjust")):
        raise ArtifactError(f"{path}: familiarity.error_prediction is {e!r}; expected describe and adjust entries "
                            "with a numeric threshold (nudge.error_prediction); re-export the model")
    check_against_domain(m, get_domain_or_fail(m.domain, path))
    required = [g.file for g in m.graphs.values()] + [CONTEXT_POINTS, FAMILIARITY, ERROR_PREDICTOR]
    unlisted = [n for n in required if n not in m.files]
    if unlisted:
        raise ArtifactError(f"{path}: {', '.join(unlisted)} missing from `files` (every file served must carry its "
                            "sha256); re-export the model")
    unlisted = [g.file for g in m.optional_graphs.values() if g.file not in m.files]
    if unlisted:
        raise ArtifactError(f"{path}: optional graph {', '.join(unlisted)} missing from `files`; re-export the model")
    if verify_files:
        check_files(directory, m.files, path, "re-run the training pipeline")
    if verify_version:
        check_version(m, directory)
    return m


def graph_spec(g: dict) -> GraphSpec:
    """A manifest's graph entry -> its GraphSpec."""
    return GraphSpec(g["file"], tuple(TensorSpec(t["name"], tuple(t["shape"]), t["dtype"]) for t in g["inputs"]),
                     tuple(TensorSpec(t["name"], tuple(t["shape"]), t["dtype"]) for t in g["outputs"]))


def check_version(m: Manifest, directory: Path) -> None:
    """The file's own ``model_version`` must be the one its content hashes to: an edit after export (a
    forged ``metrics.val_desc_accuracy``, a loosened threshold) was served under a new, plausible version."""
    path = Path(directory) / MANIFEST
    _, d = read_json(directory, MANIFEST, SCHEMA_VERSION, "run the training pipeline first (see README)")
    stated = d.get("model_version")
    if stated != m.model_version:
        raise ArtifactError(f"{path} states model_version {stated!r}, but its content hashes to "
                            f"{m.model_version!r}: the manifest was changed after export (metrics, thresholds, "
                            "projection, ...); re-export the model rather than editing its manifest")


def check_files(directory: Path, files: dict[str, str], manifest_path: Path, remedy: str) -> None:
    """Every file a manifest lists exists in ``directory`` and matches its sha256; else ArtifactError saying
    which, and ``remedy``."""
    for name, digest in files.items():
        f = directory / name
        if not f.is_file():
            raise ArtifactError(f"{f} is listed in the manifest but missing ({manifest_path}); {remedy}")
        if sha256(f) != digest:
            raise ArtifactError(f"{f} does not match its sha256 in {manifest_path} (corrupt or replaced)")


def get_domain_or_fail(name: str, path: Path) -> Domain:
    try:
        return get_domain(name)
    except Exception:
        raise ArtifactError(f"{path} is for domain {name!r}, which this build does not know") from None


def check_against_domain(m: Manifest, domain: Domain) -> None:
    """The export must match this build's contract exactly: same layout, vocabulary and graph interfaces."""
    if m.layout != domain.layout:
        raise ArtifactError(f"the {m.domain} export's trajectory layout differs from this build's; retrain")
    if m.vocab != domain.vocab:
        raise ArtifactError(f"the {m.domain} export's vocabulary differs from this build's; retrain")
    expected = expected_graphs(domain.layout, domain.vocab, m.embedding_dim)
    if set(m.graphs) != set(expected):
        raise ArtifactError(f"the {m.domain} export has graphs {sorted(m.graphs)}; expected {sorted(expected)}")
    for name, spec in expected.items():
        if m.graphs[name] != spec:
            raise ArtifactError(f"the {m.domain} export's {name} interface is {m.graphs[name]}; expected {spec}")
    # optional graphs this build knows must have its interface; ones it does not know are not read at all
    for name, spec in optional_graphs(domain.layout, m.embedding_dim).items():
        if name in m.optional_graphs and m.optional_graphs[name] != spec:
            raise ArtifactError(f"the {m.domain} export's optional {name} interface is {m.optional_graphs[name]}; "
                                f"expected {spec}; re-export the model")
