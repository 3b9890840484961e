"""Aggregates across tasks and seeds, as defined by rliable (Agarwal et al., "Deep RL at the
Edge of the Statistical Precipice", NeurIPS 2021; google-research/rliable): IQM and mean of
normalised scores with stratified-bootstrap confidence intervals, the probability of
improvement P(X > Y), and performance profiles. rliable itself cannot be installed beside
this project's pandas 3 (it pins arch < 8, whose import fails there), so the same estimators
are written here on numpy and scipy, following rliable's definitions:

- scores are a (runs, tasks) matrix per method; the stratified bootstrap resamples runs with
  replacement within each task (rliable's StratifiedBootstrap), percentile 95% intervals;
- IQM: the 25%-trimmed mean of all runs x tasks scores (metrics.aggregate_iqm);
- P(X > Y): per task, the share of (run of X, run of Y) pairs where X's score is higher, ties
  counting 1/2 (the Mann-Whitney U statistic over m n), averaged over tasks
  (metrics.probability_of_improvement);
- performance profile: the share of runs, pooled over tasks, whose score exceeds tau.

Normalised score: (final - random) / (authors' ES - random) per task, i.e. a random policy is 0
and the authors' ES final mean (analysis/reference/configurations.csv) is 1; "random" is
nsbench's own centre at generation 0 (a random initialisation), averaged over runs.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import stats as sps

from nsbench.analysis.stats import BOOTSTRAP_SEED, N_RESAMPLES


def iqm(scores: np.ndarray) -> float:
    return float(sps.trim_mean(np.asarray(scores).ravel(), 0.25))


def mean(scores: np.ndarray) -> float:
    return float(np.mean(scores))


def probability_of_improvement(x: np.ndarray, y: np.ndarray) -> float:
    """x, y: (runs, tasks) matrices (runs may differ in number)."""
    per_task = []
    for t in range(x.shape[1]):
        a, b = x[:, t][:, None], y[:, t][None, :]
        per_task.append(float(((a > b) + 0.5 * (a == b)).mean()))
    return float(np.mean(per_task))


def _resample(m: np.ndarray, rng) -> np.ndarray:
    """Stratified: runs drawn with replacement within each task (column)."""
    idx = rng.integers(0, m.shape[0], size=m.shape)
    return np.take_along_axis(m, idx, axis=0)


def interval(statistic, *matrices, reps: int = N_RESAMPLES) -> tuple[float, float, float]:
    """(point estimate, 2.5%, 97.5%) of statistic(*matrices) under the stratified bootstrap."""
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    point = statistic(*matrices)
    boot = [statistic(*(_resample(m, rng) for m in matrices)) for _ in range(reps)]
    lo, hi = np.percentile(boot, [2.5, 97.5])
    return float(point), float(lo), float(hi)


def performance_profile(scores: np.ndarray, taus: np.ndarray, reps: int = N_RESAMPLES // 4):
    """(share of runs above each tau, its 2.5% and 97.5% bands)."""
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    share = lambda m: (m.ravel()[:, None] > taus[None, :]).mean(0)  # noqa: E731
    boot = np.stack([share(_resample(scores, rng)) for _ in range(reps)])
    return share(scores), np.percentile(boot, 2.5, axis=0), np.percentile(boot, 97.5, axis=0)


def normalised_matrices(finals: pd.DataFrame, random_scores: dict, anchors: dict) -> tuple[dict, list]:
    """{method: (seeds, tasks) normalised scores} over the tasks and seeds every method has."""
    tasks = sorted(set(finals["env.name"]) & set(anchors) & set(random_scores))
    out = {}
    for method, g in finals.groupby("method.name"):
        wide = g.pivot_table(index="seed", columns="env.name", values="final")[tasks].dropna()
        lo = np.array([random_scores[t] for t in tasks])
        hi = np.array([anchors[t] for t in tasks])
        out[method] = (wide.to_numpy() - lo) / np.where(hi != lo, hi - lo, 1.0)
    return out, tasks
