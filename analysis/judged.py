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

from nsbench.analysis import audit, robustness, stats, verdicts
from nsbench.analysis.data import METHOD_LABEL, TASK_LABEL
from nsbench.core.final import FINAL_DEFINITIONS, FINAL_FRACTION, final_performance

TERMINATING = ("inverted_pendulum", "inverted_double_pendulum", "hopper", "walker2d")  # episodes can end early
COLUMNS = ["comparison", "seeds", "difference", "ci_low", "ci_high", "delta", "d/delta", "p_better", "p_worse",
           "p_within", "p_better_holm", "p_worse_holm", "p_within_holm", "verdict", "flags"]


EVALUATION = "evaluation"  # a protocol's final: the final centre's mean return on its K evaluation episodes
AUDITED = ("run_git_commit", "run_git_dirty", "run_started", "run_pieces")  # what analysis/audit.py reads of each run


def definition(final: str) -> str:
    """A final-performance definition in words."""
    if final == EVALUATION:
        return "the final centre's mean return on the protocol's evaluation episodes (the same for every run)"
    return FINAL_DEFINITIONS[final]


def per_run(metrics: pd.DataFrame, final: str) -> pd.DataFrame:
    """One row per run: task, method, seed, final performance (NaN for final=evaluation where the
    run has no evaluation episodes), whether its final window's centre episodes all ran to the
    episode's end, and what the audit reads."""
    rows = []
    for run_dir, g in metrics.groupby("run_dir", sort=True):
        g = g.sort_values("generation")
        k = max(1, math.ceil(FINAL_FRACTION * len(g)))  # the final window, as nsbench.core.final.final_performance's
        cap = g["env.max_episode_steps"].iloc[0] if "env.max_episode_steps" in g else np.nan
        full = bool((g["centre_steps"].iloc[-k:] >= cap).all()) if "centre_steps" in g and np.isfinite(cap) else False
        if final == EVALUATION:
            value = float(g["evaluation_return"].iloc[0]) if "evaluation_return" in g else math.nan
        else:
            value = final_performance(g["centre_return"].to_numpy(), final)
        rows.append({"run_dir": run_dir, "env.name": g["env.name"].iloc[0], "method.name": g["method.name"].iloc[0],
                     "seed": int(g["seed"].iloc[0]), "final": value, "full_episodes": full,
                     **{c: g[c].iloc[0] if c in g else None for c in AUDITED + ("config_hash",)}})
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


def _unusable(runs: pd.DataFrame, protocol) -> str | None:
    """Why an arm's runs cannot be judged (None: they can): no evaluation episodes where the protocol's
    final is their mean, or, for a confirmatory protocol, a run the audit trail rules out."""
    if protocol.final == EVALUATION and runs["final"].isna().any():
        return f"not judged: {int(runs['final'].isna().sum())} of {len(runs)} runs have no evaluation episodes"
    if protocol.confirmatory and len(runs):
        why = [w for w in audit.reasons(protocol.path, runs.itertuples()).values() if w]
        why = why or [w for w in audit.declared_configs(protocol, runs).values() if w]
        if why:
            return f"not judged: {len(why)} of {len(runs)} runs fail the protocol's audit trail ({why[0]})"
    return None


def _row(runs: pd.DataFrame, comparison, protocol) -> dict:
    task, a, b = comparison.task, comparison.a, comparison.b
    label = f"{TASK_LABEL.get(task, task)}: {METHOD_LABEL.get(a, a)} - {METHOD_LABEL.get(b, b)}"
    delta = protocol.delta(task)
    mine = runs[(runs["env.name"] == task) & runs["method.name"].isin([a, b])]
    row = {"comparison": label, "delta": delta, "_k": 0,
           "flags": _flags(runs, task, (a, b), float(protocol.anchors[task]["random"]))}
    unusable = _unusable(mine, protocol)
    if unusable:
        row.update(_n=0, seeds=f"{(mine['method.name'] == a).sum()} vs {(mine['method.name'] == b).sum()}",
                   _why=unusable)
        return row
    arms = verdicts.arms(mine, {"method.name": a}, {"method.name": b})
    row["_n"] = min(len(arms.a), len(arms.b))
    if not arms.paired:
        row.update(seeds=f"{len(arms.a)} vs {len(arms.b)}", _why=WAITING[0] if row["_n"] == 0 else WAITING[1])
        row["_n"] = 0
        return row
    d = (arms.a - arms.b).to_numpy(np.float64)
    diff, lo, hi = stats.paired_t_ci(d)
    if protocol.confirmatory:  # the test's own interval: the shifts it does not reject at the per-look level
        lo, hi = robustness.sign_flip_interval(d, protocol.threshold)
    row.update(seeds=f"{d.size} paired", difference=diff, ci_low=lo, ci_high=hi, _k=int(np.sum(d != 0)),
               **{"d/delta": diff / delta,
                  "p_better": stats.sign_flip_p(d - delta, "greater"),
                  "p_worse": stats.sign_flip_p(d + delta, "less"),
                  "p_within": max(stats.sign_flip_p(d + delta, "greater"), stats.sign_flip_p(d - delta, "less"))})
    return row


DECISIVE = ("holds", "fails", "negligible")
WAITING = ("not judged: no runs", "not judged: the arms share no seeds (the protocol pairs them by seed)")  # interim
# where the protocol's seeds are still to come
BLINDED = ("difference", "ci_low", "ci_high", "d/delta", "p_better", "p_worse", "p_within", "p_better_holm",
           "p_worse_holm", "p_within_holm")  # an interim confirmatory row prints none of these


def family(runs: pd.DataFrame, protocol, claim: str) -> pd.DataFrame:
    """The claim's declared rows, Holm within the family at alpha / 2 per direction, and verdicts.
    A sequential protocol judges each look's first seeds at its per-look threshold; a row's verdict is
    the first look's that decides it, interim while a look it needs is not complete."""
    if not protocol.sequential:
        return _judged(runs, protocol, claim, protocol.seeds, protocol.alpha / 2)
    at = [_judged(runs[runs["seed"].isin(protocol.seeds[:n])], protocol, claim, protocol.seeds[:n],
                  protocol.threshold) for n in protocol.looks]
    out, last = [], len(at)
    for i in range(len(at[0])):
        for look, (n, table) in enumerate(zip(protocol.looks, at), 1):
            row, v = table.iloc[i].copy(), str(table.iloc[i]["verdict"])
            if v in DECISIVE:
                row["verdict"] = f"{v} (look {look} of {last}, {n} seeds)"
                break
            if v.startswith("not judged"):  # the runs cannot be judged at any look: say why, once
                break
            if v.startswith("interim") or look == last:
                before = f"; look {look - 1}: {out_verdict}" if look > 1 else ""
                row["verdict"] = (f"interim ({v[len('interim ('):-1]} for look {look} of {last}{before})"
                                  if v.startswith("interim") else f"{v} (look {look} of {last}, {n} seeds)")
                break
            out_verdict = v
        out.append(row)
    return pd.DataFrame(out).reset_index(drop=True)


def _judged(runs: pd.DataFrame, protocol, claim: str, seeds, half: float) -> pd.DataFrame:
    """The family's rows on these seeds, each direction at `half` after Holm."""
    rows = [_row(runs, c, protocol) for c in protocol.family(claim)]
    m, n_declared = len(rows), len(seeds)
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
        if "_why" in r and not (r["_why"] in WAITING and n_declared):
            r["verdict"] = r.pop("_why")
        elif n < n_declared:
            r.pop("_why", None)  # no (paired) runs yet: the declared ones are still to come
            r["verdict"] = f"interim ({n} of {n_declared} seeds)"
            if protocol.confirmatory:  # no numbers before the look is complete: nothing to watch as runs arrive
                r.update({c: np.nan for c in BLINDED}, flags="")
        elif n < stats.MIN_SEEDS:
            r["verdict"] = f"not judged: too few seeds ({n}; a verdict needs {stats.MIN_SEEDS})"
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
            f"performance: {definition(protocol.final)}; alpha {protocol.alpha:g} family-wise, each "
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
            "episode, on a task whose episodes can end early)." + ("" if protocol.confirmatory else
                                                                   " The interval is the paired t interval."), "",
            *_declared_more(protocol)]


def _declared_more(protocol) -> list[str]:
    """What a confirmatory protocol adds: its evaluation episodes, its looks, how n was chosen, the audit."""
    said = []
    if protocol.evaluation:
        said.append(f"Final performance is the final centre's mean return on {protocol.evaluation['episodes']} "
                    f"evaluation episodes (evaluation.seed {protocol.evaluation['seed']}: the same starting states "
                    "for every run).")
    if protocol.sequential:
        looks = protocol.looks
        said.append(f"Sequential plan: looks at {' and '.join(map(str, looks))} seeds (the protocol's seeds in "
                    f"order), each judged at {protocol.threshold:.4g} per direction after Holm (Pocock: one threshold "
                    "for every look, found by simulation to keep each direction's family-wise error at alpha/2); "
                    "a row's verdict is the first look's that decides it.")
    if protocol.power:
        said.append(f"Seeds chosen: {protocol.power.get('chosen', '')}".rstrip())
    if protocol.confirmatory:
        said.append(f"The interval is the sign-flip test's own: the shifts of the per-seed differences neither "
                    f"one-sided test rejects at {protocol.threshold:.4g} (a {1 - 2 * protocol.threshold:.1%} interval), "
                    "not the t interval.")
        said.append("Audit trail (analysis/audit.py): a row is judged only from runs made from a commit that holds "
                    "this protocol as it reads now, with no uncommitted changes, begun after the protocol's commit; "
                    "any other run makes the row *not judged*, with the reason.")
    return [" ".join(said), ""] if said else []
