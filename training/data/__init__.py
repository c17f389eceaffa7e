"""Training data: each domain's recorded behaviours, labelled pairs of them, and their torch tensors.

- :mod:`training.data.pairs`: :class:`Pairs`, forming and splitting labelled pairs (both protocols).
- :mod:`training.data.nav2d`, :mod:`training.data.reacher`: each domain's behaviour generator.
- :mod:`training.data.tensors`: pairs as torch tensors, the batches the losses read.
"""

from training.data.pairs import Pairs, label_pairs, make_pairs, split

__all__ = ["Pairs", "label_pairs", "make_pairs", "split"]
