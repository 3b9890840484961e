"""Statistics shared by the figures and the report: bootstrap CIs (scipy), IQM, the Welch and
paired t intervals of a difference (the effect's size; a percentile bootstrap of a mean over 3
values has 10 distinct resamples and too narrow intervals), exact permutation tests (what a
verdict reads, analysis/verdicts.py), power, and power-law fits."""

from __future__ import annotations

import math

import numpy as np
from scipy import stats

BOOTSTRAP_SEED = 0        # fixed: figures regenerate identically
CONFIDENCE = 0.95
N_RESAMPLES = 2000


def float64(*arrays) -> tuple[np.ndarray, ...]:
    """Each input as a float64 array: integer or float32 scores give the numbers their float64
    values give (tests/analysis/test_stats.py checks every statistic that takes scores)."""
    return tuple(np.asarray(x, dtype=np.float64) for x in arrays)


def iqm(x) -> float:
    """Interquartile mean: the mean of the middle 50% (Agarwal et al. 2021), robust to outliers."""
    x = np.asarray(x)
    return float(stats.trim_mean(x, 0.25)) if x.size else math.nan  # (trim_mean would warn)


def bootstrap_ci(x, statistic=np.mean) -> tuple[float, float]:
    """95% percentile-bootstrap CI of `statistic` over seeds; (x, x) for a single seed."""
    x = np.asarray(x)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return math.nan, math.nan
    if x.min() == x.max():  # one seed, or all equal: no spread to resample
        return float(x[0]), float(x[0])
    res = stats.bootstrap((x,), statistic, n_resamples=N_RESAMPLES, random_state=np.random.default_rng(BOOTSTRAP_SEED),
                          method="percentile", confidence_level=CONFIDENCE)
    return float(res.confidence_interval.low), float(res.confidence_interval.high)


def diff_ci(a, b) -> tuple[float, float, float]:
    """Difference of means mean(a) - mean(b) with a 95% bootstrap CI (independent samples)."""
    a, b = float64(a, b)
    d = float(a.mean() - b.mean())
    if a.size < 2 or b.size < 2:
        return d, math.nan, math.nan
    # (scipy calls a statistic without an axis argument one resample at a time: vectorized=False)
    res = stats.bootstrap((a, b), lambda x, y: np.mean(x) - np.mean(y), n_resamples=N_RESAMPLES,
                          random_state=np.random.default_rng(BOOTSTRAP_SEED), method="percentile",
                          confidence_level=CONFIDENCE)
    return d, float(res.confidence_interval.low), float(res.confidence_interval.high)


def band(values_by_seed: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean over seeds (rows) per column with a 95% bootstrap band, resampling seeds."""
    v = np.asarray(values_by_seed)
    mean = np.nanmean(v, axis=0)
    if v.shape[0] < 2:
        return mean, mean.copy(), mean.copy()
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    idx = rng.integers(v.shape[0], size=(N_RESAMPLES // 4, v.shape[0]))  # seeds 0..n-1, with replacement
    boot = np.nanmean(v[idx], axis=1)  # (resamples, columns)
    lo, hi = np.nanpercentile(boot, [2.5, 97.5], axis=0)
    return mean, lo, hi


MIN_SEEDS = 5  # fewer runs per arm: no claim gets "holds" or "fails", whatever its interval


def welch_diff_ci(a, b, confidence: float = CONFIDENCE) -> tuple[float, float, float]:
    """mean(a) - mean(b) with the Welch t interval (unequal variances, Welch-Satterthwaite df)."""
    a, b = float64(a, b)
    d = float(a.mean() - b.mean())
    if a.size < 2 or b.size < 2:
        return d, math.nan, math.nan
    va, vb = a.var(ddof=1) / a.size, b.var(ddof=1) / b.size
    se = np.sqrt(va + vb)
    if se == 0:
        return d, d, d
    df = (va + vb) ** 2 / (va**2 / (a.size - 1) + vb**2 / (b.size - 1))
    half = stats.t.ppf(0.5 + confidence / 2, df) * se
    return d, float(d - half), float(d + half)


def loglog_slope(sizes, times) -> float:
    """Least-squares slope of log(time) on log(size): 0 flat, 1 linear in the size."""
    return float(np.polyfit(np.log(sizes), np.log(times), 1)[0])


# --- exact permutation tests, the paired interval, power (analysis/verdicts.py) -------------

EXACT_FLIPS = 16               # paired: every one of the 2^n sign flips up to n = 16 seeds, sampled beyond
EXACT_RELABELLINGS = 20_000    # two samples: every relabelling while C(na + nb, na) is at most this, sampled beyond
N_PERMUTATIONS = 20_000        # sampled tests: this many random relabellings, p = (1 + hits) / (1 + N)
PERMUTATION_SEED = 0


def paired_t_ci(d, confidence: float = CONFIDENCE) -> tuple[float, float, float]:
    """Mean of per-seed differences with its t interval (n - 1 degrees of freedom)."""
    (d,) = float64(d)
    mean = float(d.mean()) if d.size else math.nan  # (an empty mean would warn)
    if d.size < 2:
        return mean, math.nan, math.nan
    half = stats.t.ppf(0.5 + confidence / 2, d.size - 1) * d.std(ddof=1) / np.sqrt(d.size)
    return mean, float(mean - half), float(mean + half)


def tolerance(observed):
    """How far below (above) the observed statistic a relabelling's still ties with it: float sums
    of the same values in another order differ by rounding (tested:
    test_the_observed_flip_counts_however_its_sum_rounds). 1e-12, relative beyond 1."""
    return 1e-12 * np.maximum(1.0, np.abs(observed))


def _tail(perm: np.ndarray, observed: float, alternative: str, exact: bool) -> float:
    if alternative not in ("greater", "less"):
        raise ValueError(f"alternative={alternative!r}: allowed are greater, less")
    tol = tolerance(observed)
    if alternative == "greater":
        hits = np.count_nonzero(perm >= observed - tol)
    else:
        hits = np.count_nonzero(perm <= observed + tol)
    return hits / perm.size if exact else (hits + 1) / (perm.size + 1)


def _signs(n: int) -> np.ndarray:
    return 1 - 2 * ((np.arange(2**n)[:, None] >> np.arange(n)[None, :]) & 1)


def sign_flip_p(d, alternative: str, n_resamples: int = N_PERMUTATIONS) -> float:
    """One-sided p of mean(d) > 0 ("greater") or < 0 ("less") by flipping the signs of the per-seed
    differences: exact over all 2^n flips up to EXACT_FLIPS seeds, sampled beyond. Valid for any
    distribution symmetric under H0 (the arms exchangeable within a seed)."""
    (d,) = float64(d)
    if d.size == 0:
        return math.nan
    exact = d.size <= EXACT_FLIPS
    signs = _signs(d.size) if exact else \
        np.random.default_rng(PERMUTATION_SEED).choice([-1.0, 1.0], size=(n_resamples, d.size))
    return _tail(signs @ d, float(d.sum()), alternative, exact)


def relabelling_is_exact(na: int, nb: int) -> bool:
    """Whether permutation_p enumerates all C(na + nb, na) relabellings (or samples them)."""
    return math.comb(na + nb, na) <= EXACT_RELABELLINGS


def permutation_p(a, b, alternative: str, n_resamples: int = N_PERMUTATIONS) -> float:
    """One-sided p of mean(a) - mean(b) > 0 ("greater") or < 0 ("less") over relabellings of the
    pooled values: exact while C(na + nb, na) <= EXACT_RELABELLINGS, sampled beyond. Exact size
    under H0 (exchangeable arms) for any distribution: two-valued, heavy-tailed or tied."""
    import itertools

    a, b = float64(a, b)
    if a.size == 0 or b.size == 0:
        return math.nan
    pooled, na = np.r_[a, b], a.size
    exact = relabelling_is_exact(na, b.size)
    if exact:
        idx = np.array(list(itertools.combinations(range(pooled.size), na)))
    else:
        rng = np.random.default_rng(PERMUTATION_SEED)
        idx = np.argsort(rng.random((n_resamples, pooled.size)))[:, :na]  # each row a random order
    sum_a = pooled[idx].sum(axis=1)
    perm = sum_a / na - (pooled.sum() - sum_a) / b.size
    return _tail(perm, float(a.mean() - b.mean()), alternative, exact)


def permutation_floor(alpha: float, paired: bool) -> int:
    """The fewest seeds per arm at which the exact permutation test can reach one-sided `alpha`."""
    n = 1
    while (0.5**n if paired else 1 / math.comb(2 * n, n)) > alpha:
        n += 1
    return n


def t_power_n(effect: float, var: float, paired: bool, alpha: float, power: float = 0.8, most: int = 1000) -> int | None:
    """Fewest seeds per arm for a one-sided t test at `alpha` to have `power` when the true
    effect and (per-seed difference, or per-arm) variance are these (noncentral t); None beyond `most`."""
    if var <= 0:
        return 2
    for n in range(2, most + 1):
        df = n - 1 if paired else 2 * n - 2
        ncp = abs(effect) / np.sqrt(var / n if paired else 2 * var / n)
        if stats.nct.sf(stats.t.ppf(1 - alpha, df), df, ncp) >= power:
            return n
    return None
