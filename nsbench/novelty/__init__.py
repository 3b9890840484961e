"""Novelty scorers. Each knows only arrays: `.score(B)`, `.add(B)`, `.update()`."""

from nsbench.novelty.autoencoder import AENovelty, KSparseAutoencoder
from nsbench.novelty.knn import KNNNovelty

__all__ = ["AENovelty", "KNNNovelty", "KSparseAutoencoder"]
