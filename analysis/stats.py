"""Statistics shared by the figures and the report: bootstrap CIs (scipy), IQM."""

from __future__ import annotations

import numpy as np
from scipy import stats

BOOTSTRAP_SEED = 0        # fixed: figures regenerate identically
CONFIDENCE = 0.95
N_RESAMPLES = 2000


def iqm(x) -> float:
    """Interquartile mean: the mean of the middle 50% (Agarwal et al. 2021), robust to outliers."""
    x = np.asarray(x, dtype=np.float64)
    return float(stats.trim_mean(x, 0.25)) if x.size else float("nan")


def bootstrap_ci(x, statistic=np.mean) -> tuple[float, float]:
    """95% percentile-bootstrap CI of `statistic` over seeds; (x, x) for a single seed."""
    x = np.asarray(x, dtype=np.float64)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return float("nan"), float("nan")
    if x.size == 1 or np.all(x == x[0]):
        return float(x[0]), float(x[0])
    res = stats.bootstrap((x,), statistic, confidence_level=CONFIDENCE, n_resamples=N_RESAMPLES,
                          method="percentile", random_state=np.random.default_rng(BOOTSTRAP_SEED))
    return float(res.confidence_interval.low), float(res.confidence_interval.high)


def diff_ci(a, b) -> tuple[float, float, float]:
    """Difference of means mean(a) - mean(b) with a 95% bootstrap CI (independent samples)."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    d = float(a.mean() - b.mean())
    if a.size < 2 or b.size < 2:
        return d, float("nan"), float("nan")
    res = stats.bootstrap((a, b), lambda x, y: np.mean(x) - np.mean(y), confidence_level=CONFIDENCE,
                          n_resamples=N_RESAMPLES, method="percentile", vectorized=False,
                          random_state=np.random.default_rng(BOOTSTRAP_SEED))
    return d, float(res.confidence_interval.low), float(res.confidence_interval.high)


def band(values_by_seed: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean over seeds (rows) per column with a 95% bootstrap band, resampling seeds."""
    v = np.asarray(values_by_seed, dtype=np.float64)
    mean = np.nanmean(v, axis=0)
    if v.shape[0] < 2:
        return mean, mean.copy(), mean.copy()
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    idx = rng.integers(0, v.shape[0], size=(N_RESAMPLES // 4, v.shape[0]))
    boot = np.nanmean(v[idx], axis=1)  # (resamples, columns)
    lo, hi = np.nanpercentile(boot, [2.5, 97.5], axis=0)
    return mean, lo, hi
