"""Synthetic inputs for recordings: random trajectories of a domain's layout, a random embedding context,
and one Recorder call of each kind with them. Used by the soak (``tools/recording_soak.py``) and the
recording tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from nudge.domains import Domain
from service.recording.context import EmbeddingContext
from service.recording.recorder import Recorder


def random_context(rng: np.random.Generator, dim: int) -> EmbeddingContext:
    return EmbeddingContext(mean=rng.normal(size=dim), components=rng.normal(size=(3, dim)),
                            points=rng.normal(size=(300, 3)))


def random_trajectory(rng: np.random.Generator, d: Domain, *lead: int) -> np.ndarray:
    """Random states inside each field's range (clipped to ±π for unbounded angles)."""
    lows = np.array([max(f.low, -np.pi) for f in d.layout.fields])
    highs = np.array([min(f.high, np.pi) for f in d.layout.fields])
    return rng.uniform(lows, highs, size=(*lead, *d.layout.shape)).astype(np.float32)


def call(recorder: Recorder, kind: str, d: Domain, rng: np.random.Generator, dim: int) -> Path:
    """One recording of ``kind`` with synthetic inputs."""
    z = lambda *s: rng.normal(size=(*s, dim)).astype(np.float32)  # noqa: E731
    words = tuple(g.words[rng.integers(len(g.words))] for g in d.vocab.groups)
    actions = lambda: rng.uniform(-1, 1, size=(d.layout.length - 1, 2)).astype(np.float32)  # noqa: E731
    if kind == "adjust":
        return recorder.adjust(domain=d, original=random_trajectory(rng, d), adjusted=random_trajectory(rng, d),
                               realized=random_trajectory(rng, d), point_before=z(), point_after=z(),
                               feedback_vector=z(), feedback_text="move left", words=words,
                               summary="fingertip moved 4.8 cm at 3° (≤ 45°): passed", actions=actions())
    if kind == "conversation":
        turns = [(f"turn {k + 1}", "move left", random_trajectory(rng, d), "passed", rng.normal(size=2) * 0.05)
                 for k in range(3)]
        return recorder.conversation(domain=d, original=random_trajectory(rng, d), turns=turns)
    if kind == "describe":
        return recorder.describe(domain=d, before=random_trajectory(rng, d), after=random_trajectory(rng, d),
                                 point_before=z(), point_after=z(), text="move left",
                                 distributions={g.name: rng.dirichlet(np.ones(len(g.words))) for g in d.vocab.groups},
                                 confidence=0.5)
    lam = np.linspace(0.0, 2.0, 5)
    return recorder.extrapolate(domain=d, original=random_trajectory(rng, d), lambdas=lam,
                                trajectories=random_trajectory(rng, d, len(lam)),
                                realized=random_trajectory(rng, d, len(lam)),
                                points=z(len(lam)), point_before=z(), feedback_vector=z(), feedback_text="move left",
                                words=words, actions=[actions() for _ in lam])
