"""Claims 1-2 judged by a study's protocol (analysis/protocol.py): against the smallest effect of
interest delta, each direction at alpha / 2 with Holm within the claim's family.

Per row (a - b on one task, seeds paired; the exact sign-flip test of the per-seed differences d):
- *holds*: mean d > delta (d - delta tested > 0);
- *fails*: mean d < -delta (d + delta tested < 0);
- *negligible*: -delta < mean d < delta (two one-sided tests, each at alpha / 2);
- *inconclusive*: none of these;
- *untestable at this budget*: with k seeds whose d is not 0 (two methods that have not diverged give
  0), a directional test's smallest p is 2^-k, and after Holm at least max(m 2^-kmax, 2^-k) for the
  family's m rows (kmax: the most differing seeds of any row); where that reaches alpha / 2 no
  directional outcome could pass, and "negligible" would rest on seeds whose methods have not
  diverged, which say nothing about them (*untestable with n seeds* where all n differ). The issue
  that asked for this put the bar at alpha; a row between alpha / 2 and alpha could not pass either,
  so it is alpha / 2 here;
- *interim (k of n seeds)*: fewer seeds than the protocol declares: no verdict yet;
- *not judged: ...*: no runs, too few seeds, no delta.
Each row also says d / delta and flags where half or more of an arm's seeds sit at the task's
floor (at or below the random anchor) or cap (every centre episode of the final window runs to the
episode's end, on a task whose episodes can end early): there the difference measures the ceiling.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from nsbench.analysis import stats, verdicts
from nsbench.analysis.data import METHOD_LABEL, TASK_LABEL
from nsbench.results import FINAL_DEFINITIONS, FINAL_FRACTION, final_performance

TERMINATING = ("inverted_pendulum", "inverted_double_pendulum", "hopper", "walker2d")  # episodes can end early
COLUMNS = ["comparison", "seeds", "difference", "ci_low", "ci_high", "delta", "d/delta", "p_better", "p_worse",
           "p_within", "p_better_holm", "p_worse_holm", "p_within_holm", "verdict", "flags"]


def per_run(metrics: pd.DataFrame, final: str) -> pd.DataFrame:
    """One row per run: task, method, seed, final performance, and whether its final window's centre
    episodes all ran to the episode's end."""
    rows = []
    for run_dir, g in metrics.groupby("run_dir", sort=True):
        g = g.sort_values("generation")
        k = max(1, math.ceil(FINAL_FRACTION * len(g)))  # the final window, as results.final_performance's
        cap = g["env.max_episode_steps"].iloc[0] if "env.max_episode_steps" in g else np.nan
        full = bool((g["centre_steps"].iloc[-k:] >= cap).all()) if "centre_steps" in g and np.isfinite(cap) else False
        rows.append({"run_dir": run_dir, "env.name": g["env.name"].iloc[0], "method.name": g["method.name"].iloc[0],
                     "seed": int(g["seed"].iloc[0]), "final": final_performance(g["centre_return"].to_numpy(), final),
                     "full_episodes": full})
    return pd.DataFrame(rows)


def _flags(runs: pd.DataFrame, task: str, methods: tuple, random: float) -> str:
    said = []
    for m in methods:
        arm = runs[(runs["env.name"] == task) & (runs["method.name"] == m)]
        if not len(arm):
            continue
        floor, cap = int((arm["final"] <= random).sum()), int(arm["full_episodes"].sum()) if task in TERMINATING else 0
        name = METHOD_LABEL.get(m, m)
        if 2 * cap >= len(arm):
            said.append(f"{name}: {cap} of {len(arm)} seeds at the cap")
        if 2 * floor >= len(arm):
            said.append(f"{name}: {floor} of {len(arm)} seeds at the floor")
    return "; ".join(said)


def _row(runs: pd.DataFrame, comparison, protocol) -> dict:
    task, a, b = comparison.task, comparison.a, comparison.b
    label = f"{TASK_LABEL.get(task, task)}: {METHOD_LABEL.get(a, a)} - {METHOD_LABEL.get(b, b)}"
    delta = protocol.delta(task)
    arms = verdicts.arms(runs[runs["env.name"] == task], {"method.name": a}, {"method.name": b})
    row = {"comparison": label, "delta": delta, "_n": min(len(arms.a), len(arms.b)), "_k": 0,
           "flags": _flags(runs, task, (a, b), float(protocol.anchors[task]["random"]))}
    if not arms.paired:
        row.update(seeds=f"{len(arms.a)} vs {len(arms.b)}", _why="not judged: no runs" if row["_n"] == 0 else
                   "not judged: the arms share no seeds (the protocol pairs them by seed)")
        return row
    d = (arms.a - arms.b).to_numpy(np.float64)
    diff, lo, hi = stats.paired_t_ci(d)
    row.update(seeds=f"{d.size} paired", difference=diff, ci_low=lo, ci_high=hi, _k=int(np.sum(d != 0)),
               **{"d/delta": diff / delta,
                  "p_better": stats.sign_flip_p(d - delta, "greater"),
                  "p_worse": stats.sign_flip_p(d + delta, "less"),
                  "p_within": max(stats.sign_flip_p(d + delta, "greater"), stats.sign_flip_p(d - delta, "less"))})
    return row


def family(runs: pd.DataFrame, protocol, claim: str) -> pd.DataFrame:
    """The claim's declared rows, Holm within the family at alpha / 2 per direction, and verdicts."""
    rows = [_row(runs, c, protocol) for c in protocol.family(claim)]
    m, half, n_declared = len(rows), protocol.alpha / 2, len(protocol.seeds)
    for kind in ("p_better", "p_worse", "p_within"):
        adjusted = verdicts.holm([r.get(kind, np.nan) for r in rows])
        for r, p in zip(rows, adjusted):
            r[f"{kind}_holm"] = p
    # Holm's first step multiplies the family's smallest p (at best 2^-k for the row with the most
    # differing seeds) by m, and every adjusted p is at least that: a row's adjusted p cannot fall
    # below max(m 2^-kmax, 2^-k)
    kmax = max([r["_k"] for r in rows], default=0)
    for r in rows:
        n, k = r.pop("_n"), r.pop("_k")
        best = max(m * 2.0 ** -kmax, 2.0 ** -k)
        if "_why" in r:
            r["verdict"] = r.pop("_why")
        elif n < stats.MIN_SEEDS:
            r["verdict"] = f"not judged: too few seeds ({n}; a verdict needs {stats.MIN_SEEDS})"
        elif n < n_declared:
            r["verdict"] = f"interim ({n} of {n_declared} seeds)"
        elif best >= half:
            floor = (f"a directional test's smallest adjusted p, max({m} x 2^-{kmax}, 2^-{k}) = {best:.3g}, is >= "
                     f"alpha/2 = {half:g}")
            r["verdict"] = (f"untestable at this budget ({k} of {n} seeds differ, the rest tie: {floor})" if k < n
                            else f"untestable with {n} seeds ({floor})")
        elif r["p_better_holm"] < half:
            r["verdict"] = "holds"
        elif r["p_worse_holm"] < half:
            r["verdict"] = "fails"
        elif r["p_within_holm"] < half:
            r["verdict"] = "negligible"
        else:
            r["verdict"] = "inconclusive"
    table = pd.DataFrame(rows)
    return table[[c for c in COLUMNS if c in table]]


def three_of_four(table: pd.DataFrame, by: str = " by more than delta") -> pd.DataFrame:
    """Claim 2b as worded: NSR-AE beats NSR-KNN on three of four tasks (holds on >= 3 rows)."""
    v = table["verdict"].astype(str)
    holds, against = int((v == "holds").sum()), int(v.isin(["fails", "negligible"]).sum())
    could = holds + int(v.isin(["inconclusive"]).sum() + v.str.startswith("interim").sum())  # rows that may yet hold
    if len(table) != 4:
        word = f"not judged (the claim counts four tasks; these runs have {len(table)})"
    elif holds >= 3:
        word = "holds"
    elif len(table) - against < 3:
        word = "fails"
    elif could < 3:
        word = f"untestable ({int(v.str.startswith(('untestable', 'not judged')).sum())} of 4 rows cannot be judged)"
    elif v.str.startswith("interim").any():
        word = "interim"
    else:
        word = "inconclusive"
    summary = {"comparison": f"NSR-AE > NSR-KNN{by} on three of four tasks", "verdict": f"{word} ({holds} of "
               f"{len(table)} hold)"}
    return pd.concat([table, pd.DataFrame([summary])], ignore_index=True)


def section(protocol, md) -> list[str]:
    """What the study declared, and how claims 1-2 are judged by it."""
    kind = ("**exploratory**: declared " + protocol.declared + "; its verdicts describe these runs and confirm "
            "nothing" if not protocol.confirmatory else "**confirmatory**: declared " + protocol.declared)
    deltas = pd.DataFrame([{"task": TASK_LABEL.get(t, t), "random": protocol.anchors[t]["random"],
                            "reference": protocol.anchors[t]["reference"], "delta": protocol.delta(t)}
                           for t in protocol.tasks])
    return ["## The study's protocol", "",
            f"Claims 1, 2a and 2b are judged by `{protocol.path.relative_to(protocol.path.parents[2])}`, study "
            f"`{protocol.study}`, {kind}. Seeds {', '.join(map(str, protocol.seeds))}; {protocol.test}; final "
            f"performance: {FINAL_DEFINITIONS[protocol.final]}; alpha {protocol.alpha:g} family-wise, each "
            "direction at alpha/2, Holm within each claim's family.", "",
            f"**delta**, the smallest effect of interest per task: {protocol.delta_fraction:g} x |reference - "
            f"random| ({protocol.delta_from}):", "", md(deltas), "",
            "Each row's verdict (analysis/judged.py): *holds* when the difference exceeds +delta, *fails* when it is "
            "below -delta, *negligible* when it is within +-delta (two one-sided tests), each by the exact sign-flip "
            "test of the per-seed differences shifted by delta, Holm-adjusted (`p_*_holm`) and below alpha/2; "
            "else *inconclusive*. *Untestable at this budget*: with k seeds whose difference is not 0 (methods that "
            "have not diverged tie exactly) a directional test's smallest p is 2^-k, and after Holm at least "
            "max(m 2^-kmax, 2^-k) for the family's m rows; where that reaches alpha/2 no directional outcome could "
            "pass, and *negligible* would rest on tied seeds, which say nothing about the methods (*untestable with "
            "n seeds* where all n differ). *Interim (k of n seeds)* until the protocol's seeds are all in. `d/delta` is "
            "the difference in units of delta; `flags` names an arm with half or more of its seeds at the task's "
            "floor (at or below random) or cap (every centre episode of the final window lasting the whole "
            "episode, on a task whose episodes can end early). The interval is the paired t interval.", ""]
