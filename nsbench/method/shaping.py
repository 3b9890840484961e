"""Fitness shaping: returns and novelty become one score per member (step 4 of the paper's loop)."""

from __future__ import annotations

import numpy as np


def average_ranks(x: np.ndarray) -> np.ndarray:
    """Ranks from 1, ties sharing their average rank, NaN anywhere giving all NaN: exactly
    scipy.stats.rankdata's default (tests/method/test_shaping.py compares them), without the 0.9 s that
    importing scipy.stats adds to every run's start-up."""
    x = np.asarray(x).ravel()
    if np.isnan(x).any():
        return np.full(x.shape, np.nan)
    order = np.argsort(x, kind="mergesort")
    inverse = np.empty(x.size, dtype=np.intp)
    inverse[order] = np.arange(x.size)
    ordered = x[order]
    starts = np.r_[True, ordered[1:] != ordered[:-1]]
    group = np.cumsum(starts)[inverse]  # 1-based tie group of each member
    bounds = np.r_[np.nonzero(starts)[0], x.size]  # where each group starts, then n
    return 0.5 * (bounds[group] + bounds[group - 1] + 1)


def centred_ranks(x: np.ndarray) -> np.ndarray:
    """Ranks scaled to [-0.5, 0.5]; ties share their average rank, so an all-equal input
    (e.g. novelty against an empty archive) gives all zeros and no update."""
    x = np.asarray(x)
    if x.size < 2:
        return np.zeros(x.shape)
    return (average_ranks(x) - 1.0) / (x.size - 1) - 0.5


def authors_centred_ranks(x: np.ndarray) -> np.ndarray:
    """The authors' centred ranks (rajcscw/novelty-guided-rl at 612a1c7, core_components/
    estimators.py, _fit_rank_scaler): ranks by argsort, then a dict from value to rank, so every
    tied value gets the rank of its last occurrence (a defect: tied members do not share their
    average rank, and the scores no longer sum to zero); float32.
    Ties are ordered by a stable sort: their numpy quicksort's order among ties is an
    implementation detail (it differs between numpy versions and CPUs), so a stable sort is
    the one way to make this rule give the same numbers on every machine. Under a stable sort
    the last occurrence of a value holds the highest rank of its ties, whatever order the
    members come in, so their member order (+eps members first) need not be replayed."""
    x = np.asarray(x)
    ranks = np.empty(len(x), dtype=np.float32)
    ranks[x.argsort(kind="stable")] = np.arange(len(x))
    centred = ranks / np.float32(max(len(x) - 1, 1)) - np.float32(0.5)
    by_value = dict(zip(x.tolist(), centred))
    return np.array([by_value[v] for v in x.tolist()], dtype=np.float64)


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
