"""The sentence encoder's runtime, shared by serving and training: onnxruntime and the ``tokenizers``
library, no torch. Both are imported when an encoder is built, not with this module, so ``nudge`` stays
numpy-only (the ``serve`` and ``train`` extras install them).

:class:`TextEncoder` loads ``artifacts/text/`` (:mod:`nudge.text.manifest`: every file's sha256 checked),
embeds phrases (at most ``max_tokens`` word pieces each, so a hostile text costs a bounded amount), and
reads a direction phrase as the direction whose nearest prototypes are closest: the mean cosine of its
``top_k`` nearest prototypes is its score, a softmax at the calibrated temperature its probability. Below
the calibrated threshold the phrase is not read: :class:`Unsure` names the nearest readings.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from nudge.errors import ArtifactError
from nudge.text import manifest as tm
from nudge.text.rules import DIRECTIONS, PhraseReading, Unsure

if TYPE_CHECKING:
    import onnxruntime as ort


class TextEncoder:
    def __init__(self, directory: Path, options: ort.SessionOptions | None = None):
        """``options``: the onnxruntime session options (the server passes its own,
        ``service.models.session_options``); None: onnxruntime's defaults."""
        import onnxruntime as ort
        from tokenizers import Tokenizer

        directory = Path(directory)
        self.manifest = m = tm.load(directory)
        try:
            self.session = ort.InferenceSession(str(directory / tm.ENCODER), sess_options=options,
                                                providers=["CPUExecutionProvider"])
        except Exception as e:  # onnxruntime raises its own classes for unreadable models
            raise ArtifactError(f"{directory / tm.ENCODER} is not a loadable ONNX model: "
                                f"{str(e).splitlines()[0]}") from None
        names = tuple(i.name for i in self.session.get_inputs())
        outputs = tuple(o.name for o in self.session.get_outputs())
        if names != tm.INPUTS or outputs != (tm.OUTPUT,):
            raise ArtifactError(f"{directory / tm.ENCODER} has inputs {names} and outputs {outputs}; expected "
                                f"{tm.INPUTS} and ({tm.OUTPUT!r},); re-export with `python -m training text`")
        try:
            self.tokenizer = Tokenizer.from_file(str(directory / tm.TOKENIZER))
        except Exception as e:  # the tokenizers library raises a bare Exception for a bad file
            raise ArtifactError(f"{directory / tm.TOKENIZER} is not a tokenizer file: {e}") from None
        self.tokenizer.enable_truncation(max_length=m.max_tokens)
        self.tokenizer.no_padding()
        # the tokenizer's whole words (not "##" pieces): the dictionary typos are told from real words by
        self.words = frozenset(w for w in self.tokenizer.get_vocab() if w.isalpha() and w.islower())
        prototypes = np.load(directory / tm.PROTOTYPES)
        if prototypes.shape != (len(m.directions), m.dim) or prototypes.dtype != np.float32:
            raise ArtifactError(f"{directory / tm.PROTOTYPES} is {prototypes.dtype} {prototypes.shape}; expected "
                                f"float32 {(len(m.directions), m.dim)}")
        order = [tuple(d) for d in m.directions]
        unknown = set(order) - set(DIRECTIONS)
        if unknown:
            raise ArtifactError(f"{directory / tm.MANIFEST} names directions {sorted(unknown)} outside {DIRECTIONS}")
        # prototypes grouped by direction: one (n_d, dim) block per direction this export has
        self.directions = [d for d in DIRECTIONS if d in set(order)]
        rows = [[i for i, o in enumerate(order) if o == d] for d in self.directions]
        # one matrix, direction by direction, so that a phrase costs one product with every prototype
        self.prototypes = np.ascontiguousarray(prototypes[[i for r in rows for i in r]].T)  # (dim, n)
        self.bounds = np.cumsum([0] + [len(r) for r in rows])
        self.run_options = ort.RunOptions()

    def is_word(self, token: str) -> bool:
        """A real (lower-case) word of the encoder's vocabulary: never corrected as a typo."""
        return token in self.words

    @property
    def version(self) -> str:
        return self.manifest.version

    def embed(self, phrases: list[str]) -> np.ndarray:
        """Phrases -> (n, dim) float32 normalised embeddings (one padded batch)."""
        encodings = self.tokenizer.encode_batch(list(phrases))
        width = max(len(e.ids) for e in encodings)
        ids = np.zeros((len(encodings), width), np.int64)
        mask = np.zeros((len(encodings), width), np.int64)
        for i, e in enumerate(encodings):
            ids[i, :len(e.ids)] = e.ids
            mask[i, :len(e.ids)] = 1
        return self.session.run([tm.OUTPUT], {tm.INPUTS[0]: ids, tm.INPUTS[1]: mask}, self.run_options)[0]

    def scores(self, embeddings: np.ndarray) -> np.ndarray:
        """(n, dim) -> (n, directions): mean cosine of each direction's top_k nearest prototypes."""
        k = self.manifest.top_k
        sims = embeddings @ self.prototypes  # (n, prototypes)
        out = np.empty((len(embeddings), len(self.directions)), np.float32)
        for j in range(len(self.directions)):
            block = sims[:, self.bounds[j]:self.bounds[j + 1]]
            kk = min(k, block.shape[1])
            out[:, j] = np.partition(block, block.shape[1] - kk, axis=1)[:, -kk:].mean(axis=1)
        return out

    def probabilities(self, embeddings: np.ndarray, temperature: float | None = None) -> np.ndarray:
        return self.probabilities_of(self.scores(embeddings), temperature)

    def probabilities_of(self, scores: np.ndarray, temperature: float | None = None) -> np.ndarray:
        """Direction scores (n, directions) -> softmax probabilities at the calibrated temperature."""
        t = self.manifest.temperature if temperature is None else temperature
        s = scores / t
        s -= s.max(axis=1, keepdims=True)
        p = np.exp(s)
        return p / p.sum(axis=1, keepdims=True)

    def read(self, phrase: str) -> PhraseReading:
        """A direction phrase -> its direction and probability; :class:`Unsure` below the threshold."""
        scores = self.scores(self.embed([phrase]))
        p = self.probabilities_of(scores)[0]
        order = np.argsort(-p)
        ranked = tuple((self.directions[i], float(p[i])) for i in order[:3])
        best, confidence = ranked[0]
        if scores[0].max() < self.manifest.min_score:
            raise Unsure(phrase, float(scores[0].max()), self.manifest.min_score, ranked[:2], "similarity",
                         float(scores[0].max()))
        if confidence < self.manifest.threshold:
            raise Unsure(phrase, confidence, self.manifest.threshold, ranked[:2], similarity=float(scores[0].max()))
        return PhraseReading(best, confidence, "encoder", ranked[1:], float(scores[0].max()))


def load_optional(artifacts: Path, options: ort.SessionOptions | None) -> TextEncoder | None:
    """``artifacts/text/`` when it is there (a corrupt one stops the start); None and a log line when it is
    not: the server then reads only the grammar, as before the encoder existed. ``options``: as for
    :class:`TextEncoder`; the server and the tools that run its engine pass ``service.models.session_options()``
    (one thread per run like the other graphs: the server's pool gives the parallelism)."""
    directory = Path(artifacts) / tm.DIRECTORY
    if not directory.exists():
        logging.getLogger("service").warning(
            "no sentence encoder in %s: feedback is read by the grammar only (run `python -m training text`)",
            directory)
        return None
    return TextEncoder(directory, options)
