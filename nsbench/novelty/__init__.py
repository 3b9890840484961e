"""Novelty scorers (base.NoveltyScorer): kNN over an archive, a k-sparse autoencoder, and a GRU
sequence autoencoder (sequence.py: the paper's conjecture).

Loaded lazily, so reading the kNN metrics or the null scorer does not import torch.
"""

import importlib

_WHERE = {"AENovelty": "autoencoder", "KSparseAutoencoder": "autoencoder", "KNNNovelty": "knn",
          "NoNovelty": "base", "NoveltyScorer": "base", "SeqAENovelty": "sequence"}
__all__ = sorted(_WHERE)
# the config's novelty kinds (nsbench/config/novelty.py) that train a torch model: torch's kernels decide
# only their runs' numbers (an ES or kNN run never imports torch; nsbench/results/identity.py)
TORCH_KINDS = ("ae", "seq_ae")


def __getattr__(name):
    if name in _WHERE:
        return getattr(importlib.import_module(f"nsbench.novelty.{_WHERE[name]}"), name)
    raise AttributeError(f"module 'nsbench.novelty' has no attribute {name!r}")
