"""Statistics shared by the figures and the report: bootstrap CIs (scipy), IQM, and for claims
the Welch t interval of a difference of means, whose coverage holds at the few seeds RL papers
run (tests/analysis/test_stats.py simulates it; a percentile bootstrap of a mean over 3 values
has 10 distinct resamples and too narrow intervals), the seeds a claim needs, and power-law fits."""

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


MIN_SEEDS = 5  # fewer runs per arm: no claim gets "holds" or "fails", whatever its interval


def welch_diff_ci(a, b, confidence: float = CONFIDENCE) -> tuple[float, float, float]:
    """mean(a) - mean(b) with the Welch t interval (unequal variances, Welch-Satterthwaite df)."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    d = float(a.mean() - b.mean())
    if a.size < 2 or b.size < 2:
        return d, float("nan"), float("nan")
    va, vb = a.var(ddof=1) / a.size, b.var(ddof=1) / b.size
    se = np.sqrt(va + vb)
    if se == 0:
        return d, d, d
    df = (va + vb) ** 2 / (va**2 / (a.size - 1) + vb**2 / (b.size - 1))
    half = stats.t.ppf(0.5 + confidence / 2, df) * se
    return d, float(d - half), float(d + half)


def seeds_needed(a, b, effect: float, confidence: float = CONFIDENCE, most: int = 1000) -> int | None:
    """Runs per arm at which the Welch interval's half-width, with the spread measured here, falls
    below |effect| (Welch-Satterthwaite degrees of freedom at n per arm, so at the measured n it
    agrees with the interval reported); None if not even `most` would do (or the spread is unknown)."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if a.size < 2 or b.size < 2 or not np.isfinite(effect) or effect == 0:
        return None
    va, vb = a.var(ddof=1), b.var(ddof=1)
    spread = va + vb
    if spread == 0:
        return 2
    for n in range(2, most + 1):
        df = (n - 1) * spread**2 / (va**2 + vb**2)
        if stats.t.ppf(0.5 + confidence / 2, df) * np.sqrt(spread / n) < abs(effect):
            return n
    return None


def loglog_slope(sizes, times) -> float:
    """Least-squares slope of log(time) on log(size): 0 flat, 1 linear in the size."""
    x, y = np.log(np.asarray(sizes, dtype=np.float64)), np.log(np.asarray(times, dtype=np.float64))
    return float(np.polyfit(x, y, 1)[0])
