"""From runs to a verdict a statistician would sign: the seed is the unit, arms that share seeds
are paired, the p-value is an exact permutation test, every claim's family is Holm-corrected,
"no effect" is tested for equivalence, and the seeds a decision needs come from power.

A comparison has two arms (a, b), each a set of runs. Per arm, each seed's runs are averaged
over the configurations the claim pools (layouts, NS and NSR), so 18 runs from 3 seeds count as
3. Where both arms hold the same seeds (a sweep runs every method on every seed, from the same
initial policy and noise: common random numbers), the test is on per-seed differences (exact
sign-flip permutation; paired t interval); otherwise on the two samples (exact relabelling
permutation; Welch interval). A directional claim is tested one-sided in the claimed direction
("holds"), and one-sided the other way ("fails"); an equivalence claim by two one-sided tests
against +-margin (TOST). Holm's step-down correction is applied within each claim's family, and
the verdict reads the adjusted p.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd

from nsbench.analysis import stats

ALPHA = 0.05
IDENTICAL = "identical runs: these methods have not diverged at this budget"


@dataclasses.dataclass
class Arms:
    """Per-seed values of the two arms, and what was left out (and why)."""
    a: pd.Series               # seed -> value
    b: pd.Series
    runs_a: int
    runs_b: int
    excluded: list             # run folders whose final performance was not finite
    unshared: list             # seeds in one arm only (dropped where the others pair)

    @property
    def paired(self) -> bool:
        return len(self.a) > 0 and set(self.a.index) == set(self.b.index)


def per_seed(finals: pd.DataFrame, cond: dict, pooled: tuple = ()) -> tuple[pd.Series, int, list]:
    """One value per seed: the mean of that seed's runs over the pooled configuration keys. A
    seed with a non-finite run is left out whole (its mean over the rest would be biased), and
    its run is named. Two runs of one (seed, configuration) are an error naming both."""
    m = np.ones(len(finals), dtype=bool)
    for k, v in cond.items():
        m &= finals[k].isin(v if isinstance(v, (list, tuple, set)) else [v]).to_numpy()
    rows = finals[m]
    keys = ["seed", *pooled]
    dup = rows[rows.duplicated(keys, keep=False)]
    if len(dup):
        first = dup.sort_values("run_dir").groupby(keys)["run_dir"].apply(list).iloc[0]
        raise ValueError(f"two runs of one seed and configuration ({', '.join(map(str, first[:2]))}): "
                         "remove one (or pack them apart)")
    finite = np.isfinite(rows["final"].to_numpy())
    bad = rows[~finite]
    rows = rows[~rows["seed"].isin(set(bad["seed"]))]
    return rows.groupby("seed")["final"].mean(), len(rows), sorted(bad["run_dir"].astype(str))


def arms(finals: pd.DataFrame, a: dict, b: dict, pooled: tuple = ()) -> Arms:
    """The two arms, paired on the seeds they share (every method of a sweep runs each seed from
    the same initial policy and noise); seeds in one arm only are named and left out. Without a
    shared seed: two independent samples."""
    xa, ra, ba = per_seed(finals, a, pooled)
    xb, rb, bb = per_seed(finals, b, pooled)
    common = sorted(set(xa.index) & set(xb.index))
    unshared = sorted(set(xa.index) ^ set(xb.index)) if common else []
    if common:
        xa, xb = xa.loc[common], xb.loc[common]
    return Arms(xa, xb, ra, rb, ba + bb, unshared)


# --- the tests ------------------------------------------------------------------------------

def test(arms: Arms, expect: str, margin: float | None = None) -> dict:
    """Effect, interval, the one-sided p-values a verdict reads, and power; expect is '>', '<'
    (directional) or '=' (equivalence within +-margin)."""
    a, b = arms.a.to_numpy(), arms.b.to_numpy()  # each seed's mean: floats
    out = {"seeds": f"{a.size} vs {b.size}" if not arms.paired else f"{a.size} paired",
           "runs": f"{arms.runs_a} vs {arms.runs_b}", "n": min(a.size, b.size), "paired": arms.paired}
    if a.size == 0 or b.size == 0:
        return {**out, "difference": np.nan, "ci_low": np.nan, "ci_high": np.nan, "p": np.nan, "p_other": np.nan,
                "test": "no data"}
    if arms.paired:
        d = a - b
        out["identical"] = bool(np.all(d == 0))
        out["tied"] = int(np.sum(d == 0))  # seeds on which the two methods have not diverged
        diff, lo, hi = stats.paired_t_ci(d)
        greater, less = stats.sign_flip_p(d, "greater"), stats.sign_flip_p(d, "less")
        name = "paired sign-flip (exact)" if d.size <= stats.EXACT_FLIPS else "paired sign-flip (sampled)"
        shift = lambda m: (stats.sign_flip_p(d + m, "greater"), stats.sign_flip_p(d - m, "less"))  # noqa: E731
    else:
        out["identical"] = False
        diff, lo, hi = stats.welch_diff_ci(a, b)
        greater, less = stats.permutation_p(a, b, "greater"), stats.permutation_p(a, b, "less")
        name = "permutation (exact)" if stats.relabelling_is_exact(a.size, b.size) else "permutation (sampled)"
        shift = lambda m: (stats.permutation_p(a + m, b, "greater"), stats.permutation_p(a - m, b, "less"))  # noqa: E731
    if np.isfinite(lo) and lo == hi:  # no spread: the interval says nothing, the permutation test decides
        lo, hi = np.nan, np.nan
    out.update(difference=diff, ci_low=lo, ci_high=hi, test=name)
    if expect == "=":
        p_low, p_high = shift(margin)
        out.update(p=max(p_low, p_high), p_other=min(greater, less) * 2, test=f"TOST +-{margin:.4g}, {name}")
    else:
        out.update(p=greater if expect == ">" else less, p_other=less if expect == ">" else greater)
    return out


def holm(p) -> np.ndarray:
    """Holm-Bonferroni step-down adjusted p-values, never above 1. A row without a p (no data yet)
    stays NaN but still counts in the family's size, as a p of 1 would: the family is what was
    declared, so a partial report cannot decide a row that the complete one would not."""
    p = np.asarray(p, dtype=np.float64)
    out = np.full(p.shape, np.nan)
    ok = np.flatnonzero(np.isfinite(p))
    order = ok[np.argsort(p[ok])]  # tied p-values come out with one adjusted value in either order
    m, running = len(p), 0.0
    for i, j in enumerate(order):
        running = max(running, min(1.0, (m - i) * p[j]))
        out[j] = running
    return out


def power_seeds(a, b, paired: bool, effect: float, alpha: float, power: float = 0.8, most: int = 1000):
    """(n, n_low, n_high): seeds per arm for `power` at one-sided `alpha` if the effect and spread
    are what was measured (noncentral t), at least the n at which the exact permutation test can
    reach alpha at all; the range from the spread's own 95% interval (chi-square)."""
    a, b = stats.float64(a, b)
    if not np.isfinite(effect) or effect == 0 or min(a.size, b.size) < 2:
        return None, None, None
    if paired:
        var, df = (a - b).var(ddof=1), a.size - 1
    else:
        var, df = (a.var(ddof=1) + b.var(ddof=1)) / 2, a.size + b.size - 2
    floor = stats.permutation_floor(alpha, paired)
    if var == 0:
        return floor, floor, floor
    lo_var = var * df / stats.stats.chi2.ppf(0.975, df)
    hi_var = var * df / stats.stats.chi2.ppf(0.025, df)
    def start(v):  # the t test's n, at least the exact test's floor; past `most` there is nothing to search
        t_n = stats.t_power_n(effect, v, paired, alpha, power, most)
        return max(floor, t_n or most + 1)

    n = [exact_power_n(effect, v, paired, alpha, power, start(v), most) for v in (var, lo_var, hi_var)]
    return tuple(None if k is None or k > most else k for k in n)


def exact_power_n(effect: float, var: float, paired: bool, alpha: float, power: float, start: int, most: int, sims: int = 300) -> int | None:
    """From the t test's n up: the first n at which the exact test itself (its discreteness
    matters near its floor) has `power` on normal data of this effect and variance, by a seeded
    simulation. Beyond EXACT_FLIPS seeds the t test's n stands (the two agree there)."""
    if start > most:
        return None
    n = start
    while n <= min(most, stats.EXACT_FLIPS):
        rng = np.random.default_rng(n)
        sd = np.sqrt(var)
        if paired:
            signs = stats._signs(n)
            d = rng.normal(abs(effect), sd, size=(sims, n))
            perm = d @ signs.T                                   # (sims, 2^n)
            observed = d.sum(axis=1, keepdims=True)
            hits = perm >= observed - stats.tolerance(observed)  # the observed flip counts, as in stats._tail
            p = hits.mean(axis=1)
        else:
            p = np.array([stats.permutation_p(rng.normal(abs(effect), sd, n), rng.normal(0.0, sd, n), "greater",
                                              n_resamples=500)
                          for _ in range(sims)])
        if (p <= alpha).mean() >= power:
            return n
        n += 1
    return n


def verdict(row: dict, p_adj: float, p_other_adj: float, expect: str) -> str:
    if row.get("test") == "no data":
        return "no data"
    if row["n"] < stats.MIN_SEEDS:
        return f"too few seeds ({row['seeds']}; a verdict needs {stats.MIN_SEEDS} per arm)"
    if row.get("identical"):
        return IDENTICAL
    if expect == "=" and not np.isfinite(row.get("margin", np.nan)):
        return f"not judged: no equivalence margin ({getattr(row.get('margin'), 'why', 'none declared')})"
    if expect == "=":
        if p_adj < ALPHA:
            return f"equivalent within +-{row['margin']:.4g}"
        return "different" if p_other_adj < ALPHA else "not shown equivalent"
    if p_adj < ALPHA:
        return "holds"
    return "fails" if p_other_adj < ALPHA else "inconclusive"


def family(rows: list[dict], expects: list[str]) -> pd.DataFrame:
    """Holm within the family, one direction at a time: "holds" (the claimed direction) is
    controlled at ALPHA family-wise, and "fails" (the other way) likewise, so a wrong "holds" is at
    most 5% and at a true difference of 0 a verdict of either kind at most 10% (the report says
    so). Then each row's verdict and the seeds a decision would need."""
    p = holm([r["p"] for r in rows])
    q = holm([r["p_other"] for r in rows])
    out = []
    for r, pa, qa, e in zip(rows, p, q, expects):
        r = dict(r)
        r["p_holm"], r["p_holm_other_way"], r["verdict"] = pa, qa, verdict(r, pa, qa, e)
        n, lo, hi = r.pop("_power", (None, None, None))
        if e != "=" and r.get("test") != "no data" and not r.get("identical"):
            rough = " (rough: < 5 seeds)" if r["n"] < stats.MIN_SEEDS else ""
            against = r["difference"] < 0 if e == ">" else r["difference"] > 0  # measured the other way
            if np.isfinite(r["difference"]) and against:
                rough += " (to show the opposite of the claim)"
            r["seeds_needed"] = ("> 1000" if n is None else f"{n} [{lo}-{hi or '>1000'}]") + rough \
                if np.isfinite(r["difference"]) and r["n"] >= 2 else "unknown"
            tied = r.pop("tied", 0)
            if tied and r["n"] - tied < 2:  # one diverged seed: no spread to estimate power from
                r["seeds_needed"] = f"unknown ({tied} of {r['n']} seeds identical: not diverged)"
            elif tied:  # zeros shrink the spread and the effect alike: the estimate assumes they go on
                r["seeds_needed"] += f" ({tied} of {r['n']} seeds identical: not diverged)"
        else:
            r["seeds_needed"] = "-"
        r.pop("tied", None)
        out.append(r)
    return pd.DataFrame(out)


def compare(finals: pd.DataFrame, a: dict, b: dict, expect: str, label: str, extra: dict | None = None,
            pooled: tuple = (), margin: float | None = None, family_size: int = 1) -> dict:
    """One comparison's row before the family's correction (family() adds p_holm and the verdict)."""
    ar = arms(finals, {**(extra or {}), **a}, {**(extra or {}), **b}, pooled)
    row = {"comparison": label, **test(ar, expect, margin)}
    if margin is not None:
        row["margin"] = margin
    if ar.excluded:
        row["excluded (not finite)"] = "; ".join(ar.excluded)
    if ar.unshared:
        row["seeds in one arm only (left out)"] = ", ".join(map(str, ar.unshared))
    if expect != "=":
        row["_power"] = power_seeds(ar.a.to_numpy(), ar.b.to_numpy(), ar.paired, row["difference"],
                                    ALPHA / family_size)
    return row


def claim_families(finals: pd.DataFrame, comparisons, label) -> pd.DataFrame:
    """Claims on one task: comparisons (family, method a, method b), each a one-sided a > b, Holm
    within each family; label(a, b) names a row. Walker2d's and the tuned comparison's tables."""
    out = []
    for fam in dict.fromkeys(f for f, _, _ in comparisons):
        pairs = [(a, b) for f, a, b in comparisons if f == fam]
        rows = [{"claim": fam, **compare(finals, {"method.name": a}, {"method.name": b}, ">", label(a, b),
                                         family_size=len(pairs))} for a, b in pairs]
        out.append(family(rows, [">"] * len(rows)))
    return pd.concat(out, ignore_index=True).rename(columns={"p_other": "p_other_way"})

