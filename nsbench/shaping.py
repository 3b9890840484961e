"""Fitness shaping: returns and novelty become one score per member (step 4 of the paper's loop)."""

from __future__ import annotations

import numpy as np
from scipy.stats import rankdata


def centred_ranks(x: np.ndarray) -> np.ndarray:
    """Ranks scaled to [-0.5, 0.5]; ties share their average rank, so an all-equal input
    (e.g. novelty against an empty archive) gives all zeros and no update."""
    x = np.asarray(x, dtype=np.float64)
    if x.size < 2:
        return np.zeros_like(x)
    return (rankdata(x, method="average") - 1.0) / (x.size - 1) - 0.5


def combine_ranks(returns: np.ndarray, novelty: np.ndarray, w: float) -> tuple[np.ndarray, np.ndarray]:
    """s_i = w rank(F_i) + (1 - w) rank(N_i), ranks centred. A member whose return or novelty is
    not finite gets the worst rank in both. Returns (scores, mask of those members)."""
    returns = np.array(returns, dtype=np.float64)
    novelty = np.array(novelty, dtype=np.float64)
    bad = ~np.isfinite(returns) | ~np.isfinite(novelty)
    returns[bad], novelty[bad] = -np.inf, -np.inf
    return w * centred_ranks(returns) + (1.0 - w) * centred_ranks(novelty), bad
