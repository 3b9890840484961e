"""results/REPORT.md: each claim of the paper (BRIEF §4) against our runs, with 95% CIs.

Reads results only: the runs' folders, and for claim 6 the novelty timings that `make bench`
wrote (results/bench/novelty.json). It never runs a benchmark itself.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
from nsbench.analysis import stats
from nsbench.analysis.data import METHOD_LABEL, TASK_LABEL, final_per_run, tasks_in

from nsbench.results import FINAL_DEFINITIONS


def verdict(low: float, high: float, expect: str, n_a: int | None = None, n_b: int | None = None) -> str:
    """expect '>' (effect should be positive), '<' (negative) or '=' (no effect). With fewer
    than stats.MIN_SEEDS runs in an arm the verdict is "too few seeds", whatever the interval."""
    if n_a is not None and n_b is not None and min(n_a, n_b) < stats.MIN_SEEDS:
        return f"too few seeds ({n_a} and {n_b}; a verdict needs {stats.MIN_SEEDS} per arm)"
    if not np.isfinite(low) or not np.isfinite(high):
        return "inconclusive (too few seeds)"
    if expect == "=":
        return "consistent (no effect detected)" if low <= 0 <= high else "fails"
    if low <= 0 <= high:
        return "inconclusive"
    positive = low > 0
    return "holds" if positive == (expect == ">") else "fails"


def compare(finals: pd.DataFrame, a: dict, b: dict, expect: str, label: str, extra: dict | None = None) -> dict:
    """Row comparing final performance of subset a minus subset b (dicts of column == value)."""
    def pick(cond):
        m = np.ones(len(finals), dtype=bool)
        for k, v in cond.items():
            m &= finals[k].isin(v if isinstance(v, (list, tuple, set)) else [v]).to_numpy()
        return finals[m]["final"].to_numpy()

    xa, xb = pick({**(extra or {}), **a}), pick({**(extra or {}), **b})
    if xa.size == 0 or xb.size == 0:
        return {"comparison": label, "n_a": xa.size, "n_b": xb.size, "difference": np.nan,
                "ci_low": np.nan, "ci_high": np.nan, "verdict": "no data"}
    d, lo, hi = stats.welch_diff_ci(xa, xb)
    return {"comparison": label, "n_a": xa.size, "n_b": xb.size, "difference": d, "ci_low": lo, "ci_high": hi,
            "verdict": verdict(lo, hi, expect, xa.size, xb.size), "seeds_needed": _needed(xa, xb, d)}


def _needed(a, b, effect) -> str:
    """Per arm, for the interval to exclude 0 if the effect is what was measured here."""
    n = stats.seeds_needed(a, b, effect)
    return "unknown" if n is None and (len(a) < 2 or len(b) < 2) else ("> 1000" if n is None else str(n))


def claims(methods: pd.DataFrame, sparsity: pd.DataFrame, seq: pd.DataFrame, arch: pd.DataFrame,
           final: str = "paper") -> list:
    """[(claim text, DataFrame of comparisons)] from the four sweeps' per-generation metrics."""
    out = []
    fm = final_per_run(methods, ["env.name", "method.name", "seed"], final) if len(methods) else pd.DataFrame()
    if len(fm):
        rows = [compare(fm, {"method.name": "ns_ae"}, {"method.name": "ns_knn"}, ">",
                        f"{TASK_LABEL.get(t, t)}: NS-AE - NS-KNN", {"env.name": t})
                for t in tasks_in(methods) if t != "inverted_double_pendulum"]
        out.append(("1. Pure novelty with AE beats kNN on HalfCheetah, Hopper and InvertedPendulum.",
                    pd.DataFrame(rows)))
        rows = []
        for t in tasks_in(methods):
            for nsr in ("nsr_knn", "nsr_ae"):
                rows.append(compare(fm, {"method.name": nsr}, {"method.name": "es"}, ">",
                                    f"{TASK_LABEL.get(t, t)}: {METHOD_LABEL[nsr]} - ES", {"env.name": t}))
            rows.append(compare(fm, {"method.name": "nsr_ae"}, {"method.name": "nsr_knn"}, ">",
                                f"{TASK_LABEL.get(t, t)}: NSR-AE - NSR-KNN", {"env.name": t}))
        out.append(("2. NSR methods beat reward-only ES; NSR-AE beats NSR-KNN on three of four tasks.",
                    pd.DataFrame(rows)))
    if len(sparsity):
        fs = final_per_run(sparsity, ["env.name", "method.name", "novelty.sparsity", "seed"], final)
        rows = [compare(fs, {"novelty.sparsity": [0.25, 0.5]}, {"novelty.sparsity": 1.0}, ">",
                        f"{TASK_LABEL.get(t, t)}, {METHOD_LABEL[m]}: sparse (0.25, 0.5) - dense (1.0)",
                        {"env.name": t, "method.name": m})
                for t in tasks_in(sparsity) for m in ("ns_ae", "nsr_ae")]
        out.append(("3. Sparse encodings (0.25, 0.5) beat dense (1.0) in most settings.", pd.DataFrame(rows)))
    for text, df, key, name, expect_knn, expect_ae in (
            ("4. kNN degrades with longer sequences; AE improves with longer sequences (Hopper).",
             seq, "behavior.length", "L", "<", ">"),
            ("5. kNN improves with archive size; AE is insensitive to buffer size (Hopper).",
             arch, "novelty.archive_size", "size", ">", "=")):
        if len(df):
            out.append((text, _ablation(df, key, name, expect_knn, expect_ae, final)))
    return out


def _ablation(metrics: pd.DataFrame, key: str, name: str, expect_knn: str, expect_ae: str,
              final: str = "paper") -> pd.DataFrame:
    """Largest minus smallest value of one ablated key, for kNN and for AE (NS and NSR pooled)."""
    f = final_per_run(metrics, ["novelty.kind", key, "seed"], final)
    values = sorted(f[key].unique())
    hi, lo = values[-1], values[0]
    return pd.DataFrame([compare(f, {key: hi}, {key: lo}, expect, f"{kind_label}: {name}={hi} - {name}={lo}",
                                 {"novelty.kind": kind})
                         for kind, kind_label, expect in (("knn", "kNN", expect_knn), ("ae", "AE", expect_ae))])


def novelty_cost(text: str | None, where: str = "bench/novelty.json") -> pd.DataFrame | None:
    """Claim 6 from the bench's novelty timings (BC dim 100, 50 queries; the JSON text of
    bench/novelty.json, from a results root or a bundle); None if not measured."""
    if text is None:
        return None
    try:
        rows = json.loads(text)["rows"]
        return pd.DataFrame({"size": [r["archive_size"] for r in rows], "knn_ms": [r["knn_score_ms"] for r in rows],
                             "ae_ms": [r["ae_score_ms"] for r in rows]})
    except (ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"{where}: unreadable bench timings ({type(exc).__name__}: {exc})") from exc


def side_by_side(claims_by_variant: dict) -> pd.DataFrame:
    """Every comparison's verdict under each variant (where both were run)."""
    frames = []
    for variant, tables in claims_by_variant.items():
        for text, table in tables:
            if len(table):
                frames.append(table.assign(claim=text.split(".")[0], variant=variant)[
                    ["claim", "comparison", "variant", "difference", "verdict"]])
    if not frames:
        return pd.DataFrame()
    long = pd.concat(frames, ignore_index=True)
    wide = long.pivot_table(index=["claim", "comparison"], columns="variant", values="verdict", aggfunc="first")
    return wide.reset_index().rename_axis(columns=None)


def selection_bias(configs: pd.DataFrame) -> pd.DataFrame:
    """The authors' AE-vs-kNN difference judged by the AE's best configuration (what their
    figures show) and by its median one, with how many configurations each method had."""
    c = configs.set_index(["env", "method"])
    rows = []
    for task in _reference_tasks(configs):
        for ae, knn in (("ns_ae", "ns_knn"), ("nsr_ae", "nsr_knn")):
            if (task, ae) not in c.index or (task, knn) not in c.index:
                continue
            a, k = c.loc[(task, ae)], c.loc[(task, knn)]
            rows.append({"task": TASK_LABEL.get(task, task), "comparison": f"{METHOD_LABEL[ae]} - {METHOD_LABEL[knn]}",
                         "configurations": f"{int(a.configurations)} vs {int(k.configurations)}",
                         "by best AE configuration": a.best_final_mean - k.best_final_mean,
                         "by median AE configuration": a.median_final_mean - k.median_final_mean})
    return pd.DataFrame(rows)


def grid_selection(sparsity: pd.DataFrame, final: str = "paper") -> pd.DataFrame:
    """nsbench's own AE grid (the sparsity sweep): the best and the median configuration per
    task and method, i.e. how much picking the best of k moves the number a figure shows."""
    f = final_per_run(sparsity, ["env.name", "method.name", "novelty.sparsity", "novelty.hidden", "seed"], final)
    per = f.groupby(["env.name", "method.name", "novelty.sparsity", "novelty.hidden"])["final"].mean().reset_index()
    rows = []
    for (t, m), g in per.groupby(["env.name", "method.name"]):
        rows.append({"task": TASK_LABEL.get(t, t), "method": METHOD_LABEL.get(m, m), "configurations": len(g),
                     "best configuration": g["final"].max(), "median configuration": g["final"].median()})
    return pd.DataFrame(rows)


def _reference_tasks(df: pd.DataFrame) -> list[str]:
    return tasks_in(df.rename(columns={"env": "env.name"}))


def aggregate(methods: pd.DataFrame, final: str = "paper") -> pd.DataFrame:
    fm = final_per_run(methods, ["env.name", "method.name", "seed"], final)
    rows = []
    for (t, m), g in fm.groupby(["env.name", "method.name"]):
        lo, hi = stats.bootstrap_ci(g["final"])
        rows.append({"task": TASK_LABEL.get(t, t), "method": METHOD_LABEL.get(m, m), "seeds": len(g),
                     "mean": g["final"].mean(), "iqm": stats.iqm(g["final"]), "ci_low": lo, "ci_high": hi})
    return pd.DataFrame(rows)


def render(budget: str, claim_tables: list, agg: pd.DataFrame | None, cost: pd.DataFrame | None,
           cost_source: str = "bench/novelty.json", final: str = "paper", variant: str = "paper",
           bias: pd.DataFrame | None = None, grid: pd.DataFrame | None = None, aggregate=None,
           both: pd.DataFrame | None = None, coverage: pd.DataFrame | None = None) -> str:
    lines = ["# nsbench: the paper's claims, tested", "",
             f"Budget: `{budget}`, variant `{variant}`. Final performance = {FINAL_DEFINITIONS[final]}. Differences "
             "are of means over seeds, with 95% Welch t intervals (their coverage holds at few seeds; "
             "tests/analysis/test_stats.py simulates it). A claim *holds* where the interval excludes 0 in the "
             "claimed direction, *fails* where it excludes 0 the other way, and is *inconclusive* where it "
             f"contains 0; with fewer than {stats.MIN_SEEDS} runs in an arm it gets *too few seeds*, whatever the "
             "interval. `seeds_needed`: runs per arm at which the interval would exclude 0 if the difference "
             "and spread are what was measured here.", ""]
    if coverage is not None and len(coverage):
        lines += ["## The results this report read", "", _md(coverage), ""]
        short = coverage[coverage["status"] != "complete"]
        if len(short):
            lines += [f"**Partial report**: {', '.join(short['sweep'])} "
                      f"{'is' if len(short) == 1 else 'are'} not complete, so the claims drawn from "
                      f"{'it' if len(short) == 1 else 'them'} are missing or rest on fewer runs than the sweep "
                      "defines. Re-running the same `make report` runs only what is missing.", ""]
    for text, table in claim_tables:
        lines += [f"## {text}", "", _md(table), ""]
    if cost is None:
        lines += ["## 6. Novelty cost: O(archive size) per query for kNN, independent of buffer size for AE.", "",
                  f"_Not measured: no {cost_source}. `make bench` (or `make report`) writes it._", ""]
    else:
        knn, ae = stats.loglog_slope(cost["size"], cost["knn_ms"]), stats.loglog_slope(cost["size"], cost["ae_ms"])
        v = "holds" if 0.8 <= knn <= 1.2 and abs(ae) < 0.1 else "fails"
        lines += ["## 6. Novelty cost: O(archive size) per query for kNN, independent of buffer size for AE.", "",
                  _md(cost), "",
                  f"Slopes of log(time) on log(size) from {cost['size'].iloc[0]:,} to {cost['size'].iloc[-1]:,} "
                  f"archived behaviours: kNN {knn:.2f} (linear: 0.8-1.2), AE {ae:.2f} (flat: |slope| < 0.1): "
                  f"**{v}** (timings from {cost_source}).", ""]
    if agg is not None and len(agg):
        lines += ["## Final performance per task and method", "", _md(agg), ""]
    if both is not None and len(both):
        lines += ["## The paper's text and the authors' code, side by side", "",
                  "Each comparison's verdict with `variant=paper` and with `variant=authors` (README, \"The paper's "
                  "text and the authors' code\"): a claim that holds under one only depends on that behaviour.", "",
                  _md(both), ""]
    if aggregate is not None and len(aggregate[0]):
        lines += ["## Aggregates across tasks and seeds (rliable's estimators)", "",
                  "Normalised final performance (random initial policy = 0, the authors' ES final = 1), IQM and "
                  "mean with stratified-bootstrap 95% intervals, and the probability of improvement "
                  "(analysis/aggregates.py; `make fig-aggregate` draws them with performance profiles).", "",
                  _md(aggregate[0]), "", _md(aggregate[1]), ""]
    if bias is not None and len(bias):
        lines += ["## Selection bias: the authors' runs", "",
                  "Each AE method had many configurations (5 runs each), ES and kNN one or two, and the paper "
                  "shows the best. Differences of final means (the authors' logged score at the last iteration; "
                  "analysis/reference/configurations.csv):", "", _md(bias), "",
                  "Where the two columns disagree in sign, the paper's AE advantage is the choice of configuration, "
                  "not the method.", ""]
    if grid is not None and len(grid):
        lines += ["## Selection bias: nsbench's AE grid (sparsity sweep)", "",
                  "The best of k configurations against the median one, per task and method (mean over seeds): "
                  "an equal tuning budget compares best-of-k for every method, or medians.", "", _md(grid), ""]
    return "\n".join(lines)


def _md(df: pd.DataFrame) -> str:
    if df is None or df.empty:
        return "_no runs_"
    cols = list(df.columns)
    fmt = lambda v: f"{v:.4g}" if isinstance(v, (float, np.floating)) else str(v)  # noqa: E731
    out = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    out += ["| " + " | ".join(fmt(v) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join(out)
