"""Pairs as torch tensors, and the batches the losses read."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from nudge.vocab import Vocabulary
from training.data.pairs import Pairs


@dataclass(frozen=True)
class PairTensors:
    # (N, length, S) float32, physical units
    trajectories: torch.Tensor
    # (n,) int64
    first: torch.Tensor
    # (n,) int64
    second: torch.Tensor
    # (n, V) float32 bag of words of each pair's feedback
    words: torch.Tensor
    # (n, groups) int64
    labels: torch.Tensor

    @classmethod
    def of(cls, pairs: Pairs, vocab: Vocabulary) -> "PairTensors":
        return cls(torch.from_numpy(np.ascontiguousarray(pairs.trajectories, np.float32)),
                   torch.from_numpy(pairs.first), torch.from_numpy(pairs.second),
                   torch.from_numpy(vocab.bag_of_words(pairs.labels)), torch.from_numpy(pairs.labels))

    def __len__(self) -> int:
        return len(self.first)

    def batch(self, idx: torch.Tensor | slice) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        """-> tau_1 (b, length, S), tau_2 (b, length, S), words (b, V), labels (b, groups)."""
        return (self.trajectories[self.first[idx]], self.trajectories[self.second[idx]], self.words[idx],
                self.labels[idx])
