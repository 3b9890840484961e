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


def mirrored_order(n: int) -> np.ndarray:
    """The authors' member order: all +eps members, then all -eps members (nsbench interleaves
    the pairs: member 2j is +eps_j, member 2j+1 is -eps_j)."""
    return np.r_[np.arange(0, n, 2), np.arange(1, n, 2)]


def authors_centred_ranks(x: np.ndarray, order: np.ndarray | None = None) -> np.ndarray:
    """The authors' centred ranks (rajcscw/novelty-guided-rl at 612a1c7, core_components/
    estimators.py, _fit_rank_scaler): ranks by argsort in their member order, then a dict from
    value to rank, so every tied value gets the rank of its last occurrence (a defect: tied
    members do not share their average rank, and the scores no longer sum to zero); float32.
    Ties are ordered by a stable sort: their numpy quicksort's order among ties is an
    implementation detail (it differs between numpy versions and CPUs), so a stable sort is
    the one way to make this rule give the same numbers on every machine."""
    x = np.asarray(x, dtype=np.float64)
    order = np.arange(len(x)) if order is None else np.asarray(order)
    xo = x[order]
    ranks = np.empty(len(xo), dtype=int)
    ranks[xo.argsort(kind="stable")] = np.arange(len(xo))
    centred = ranks.astype(np.float32) / np.float32(max(len(xo) - 1, 1)) - np.float32(0.5)
    by_value = dict(zip(xo.tolist(), centred))
    out = np.empty(len(x))
    out[order] = [by_value[v] for v in xo.tolist()]
    return out


def combine_ranks(returns: np.ndarray, novelty: np.ndarray, w: float, ranks=centred_ranks) -> tuple[np.ndarray,
                                                                                                   np.ndarray]:
    """s_i = w rank(F_i) + (1 - w) rank(N_i), ranks centred (`ranks`: centred_ranks, or the
    authors' rule). A member whose return or novelty is not finite gets the worst rank in
    both. Returns (scores, mask of those members)."""
    returns = np.array(returns, dtype=np.float64)
    novelty = np.array(novelty, dtype=np.float64)
    bad = ~np.isfinite(returns) | ~np.isfinite(novelty)
    returns[bad], novelty[bad] = -np.inf, -np.inf
    return w * ranks(returns) + (1.0 - w) * ranks(novelty), bad
