"""How much a confirmatory row's outcome rests on choices the protocol fixed: the same paired seeds
under other final-performance definitions (the declared evaluation episodes, trailing windows of the
centre's episodes) and other paired tests (the sign-flip test of the mean, Wilcoxon's signed-rank
test, the sign test), each one-sided beyond +delta and below -delta, unadjusted. The verdict is the
declared row's alone (analysis/judged.py); this table says whether another reasonable choice would
have read the data differently. And the interval a sign-flip test gives when inverted: the shifts
of the per-seed differences it does not reject."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy import stats as sps

from nsbench.analysis import stats
from nsbench.analysis.data import METHOD_LABEL, TASK_LABEL

WINDOWS = (0.05, 0.1, 0.2)  # trailing shares of the generations: the declared 10% and either side


def sign_flip_interval(d, level: float) -> tuple[float, float]:
    """[lo, hi]: the shifts mu for which neither one-sided sign-flip test of d - mu rejects at
    `level` (a 1 - 2 level interval, the test's own, unlike the t interval). NaN for < 2 seeds."""
    (d,) = stats.float64(d)
    if d.size < 2:
        return math.nan, math.nan
    span = float(d.max() - d.min()) + abs(float(d.mean())) + 1.0

    def bound(rejects, inside, outside):  # bisect between a shift not rejected and one rejected
        for _ in range(60):
            mid = (inside + outside) / 2
            inside, outside = (inside, mid) if rejects(mid) else (mid, outside)
        return inside

    mean = float(d.mean())
    lo = bound(lambda mu: stats.sign_flip_p(d - mu, "greater") < level, mean, mean - span)
    hi = bound(lambda mu: stats.sign_flip_p(d - mu, "less") < level, mean, mean + span)
    return lo, hi


def _finals(metrics: pd.DataFrame) -> pd.DataFrame:
    """Per run: each definition's final performance."""
    rows = []
    for run_dir, g in metrics.groupby("run_dir", sort=True):
        x = g.sort_values("generation")["centre_return"].to_numpy(np.float64)
        row = {"env.name": g["env.name"].iloc[0], "method.name": g["method.name"].iloc[0], "seed": int(g["seed"].iloc[0]),
               "evaluation (declared)": float(g["evaluation_return"].iloc[0]) if "evaluation_return" in g else math.nan}
        for w in WINDOWS:
            row[f"trailing {w:.0%}"] = float(x[-max(1, math.ceil(w * x.size)):].mean())
        rows.append(row)
    return pd.DataFrame(rows)


def _tests(d: np.ndarray, delta: float) -> dict:
    above, below = d - delta, d + delta

    def rank(x, alternative):
        x = x[x != 0]
        return float(sps.wilcoxon(x, alternative=alternative).pvalue) if x.size else math.nan

    def sign(x, alternative):
        k, n = int((x > 0).sum()), int((x != 0).sum())
        return float(sps.binomtest(k if alternative == "greater" else n - k, n, 0.5, "greater").pvalue) if n else math.nan

    return {"sign-flip > delta": stats.sign_flip_p(above, "greater"), "sign-flip < -delta": stats.sign_flip_p(below, "less"),
            "sign-flip within delta": max(stats.sign_flip_p(below, "greater"), stats.sign_flip_p(above, "less")),
            "signed-rank > delta": rank(above, "greater"), "signed-rank < -delta": rank(below, "less"),
            "sign > delta": sign(above, "greater"), "sign < -delta": sign(-below, "greater")}


def table(metrics: pd.DataFrame, protocol, claim: str) -> pd.DataFrame:
    """Under each row of a confirmatory claim: every definition x test, on the row's paired seeds."""
    finals = _finals(metrics)
    rows = []
    for c in protocol.family(claim):
        t = finals[finals["env.name"] == c.task]
        a = t[t["method.name"] == c.a].set_index("seed")
        b = t[t["method.name"] == c.b].set_index("seed")
        seeds = sorted(set(a.index) & set(b.index))
        for definition in ["evaluation (declared)", *[f"trailing {w:.0%}" for w in WINDOWS]]:
            d = (a.loc[seeds, definition] - b.loc[seeds, definition]).to_numpy(np.float64) if seeds else np.array([])
            if not d.size or np.isnan(d).any():
                continue
            rows.append({"comparison": f"{TASK_LABEL.get(c.task, c.task)}: {METHOD_LABEL.get(c.a, c.a)} - "
                                       f"{METHOD_LABEL.get(c.b, c.b)}", "final": definition, "seeds": d.size,
                         "difference": float(d.mean()), **_tests(d, protocol.delta(c.task))})
    return pd.DataFrame(rows)


def complete(metrics: pd.DataFrame, protocol) -> bool:
    """Whether every declared run (each task x method x seed of the protocol) is in."""
    have = set(zip(metrics["env.name"], metrics["method.name"], metrics["seed"])) if len(metrics) else set()
    return all((t, m, s) in have for t in protocol.tasks for m in protocol.methods for s in protocol.seeds)


def section(metrics: pd.DataFrame, protocol, md) -> list[str]:
    """The report's robustness section of a confirmatory study's claims (none for an exploratory one)."""
    if protocol is None or not protocol.confirmatory or not len(metrics):
        return []
    declared = metrics[metrics["seed"].isin(protocol.seeds) & metrics["env.name"].isin(protocol.tasks)]
    lines = ["## Robustness of the confirmatory rows", "",
             "The declared rows' paired seeds under other final-performance definitions and other paired tests, "
             "each one-sided beyond +delta and below -delta, unadjusted: descriptive only, the verdicts are the "
             "declared rows' (analysis/robustness.py).", ""]
    for claim in protocol.claims:
        # blind until every declared seed of the claim's arms is in (a look's numbers are the verdict's alone)
        t = table(declared, protocol, claim) if complete(declared, protocol) else pd.DataFrame()
        lines += [f"### Claim {claim}", "", md(t) if len(t) else "_Shown once every declared run is in._", ""]
    return lines
