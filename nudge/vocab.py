"""Feedback vocabulary: mutually exclusive word groups (paper §3.1).

A feedback label names one word in every group, e.g. ``("right", "none")`` for the reacher's "move
right". The feedback encoder reads it as a bag of words: the concatenated one-hot vectors of the groups
(length :attr:`Vocabulary.size`); the feedback decoder answers one softmax per group over the same
layout. The group order and the word order inside each group are the contract: they are written into the
manifest and read back by the service.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nudge.errors import InvalidInput

Label = tuple[int, ...]
"""One word index per group, in group order."""


@dataclass(frozen=True)
class WordGroup:
    # the group's name, e.g. "x"
    name: str
    # the group's mutually exclusive words, in bin order
    words: tuple[str, ...]

    def __post_init__(self):
        if len(set(self.words)) != len(self.words):
            raise ValueError(f"group {self.name!r} repeats a word: {self.words}")


@dataclass(frozen=True)
class Vocabulary:
    # the word groups, in the order their one-hot blocks are concatenated
    groups: tuple[WordGroup, ...]

    @property
    def size(self) -> int:
        """V: the length of a bag-of-words vector."""
        return sum(len(g.words) for g in self.groups)

    @property
    def slices(self) -> tuple[slice, ...]:
        """Where each group's block sits in a bag-of-words or probability vector."""
        out, start = [], 0
        for g in self.groups:
            out.append(slice(start, start + len(g.words)))
            start += len(g.words)
        return tuple(out)

    def check(self, label: Label) -> Label:
        if len(label) != len(self.groups):
            raise InvalidInput(f"a label needs one word per group {[g.name for g in self.groups]}, got {label}")
        for g, k in zip(self.groups, label):
            if not 0 <= int(k) < len(g.words):
                raise InvalidInput(f"word index {k} is outside group {g.name!r} (0..{len(g.words) - 1})")
        return tuple(int(k) for k in label)

    def words_of(self, label: Label) -> tuple[str, ...]:
        return tuple(g.words[k] for g, k in zip(self.groups, self.check(label)))

    def bag_of_words(self, labels: list[Label] | np.ndarray) -> np.ndarray:
        """Labels (n, groups) -> bag-of-words vectors (n, V), float32."""
        labels = np.asarray(labels, dtype=np.int64).reshape(-1, len(self.groups))
        out = np.zeros((len(labels), self.size), np.float32)
        for j, s in enumerate(self.slices):
            out[np.arange(len(labels)), s.start + labels[:, j]] = 1.0
        return out

    def argmax(self, probabilities: np.ndarray) -> np.ndarray:
        """Per-group probabilities (n, V) -> the most likely label of each row (n, groups)."""
        probabilities = np.asarray(probabilities).reshape(-1, self.size)
        return np.stack([probabilities[:, s].argmax(axis=1) for s in self.slices], axis=1)

    def to_json(self) -> list[dict]:
        return [{"name": g.name, "words": list(g.words)} for g in self.groups]

    @classmethod
    def from_json(cls, groups: list[dict]) -> "Vocabulary":
        return cls(tuple(WordGroup(g["name"], tuple(g["words"])) for g in groups))
