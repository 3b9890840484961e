"""results/REPORT.md: each claim of the paper (BRIEF §4) against our runs, with 95% CIs.

Reads results only: the runs' folders, and for claim 6 the novelty timings that `make bench`
wrote (results/bench/novelty.json). It never runs a benchmark itself.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from nsbench.analysis import judged, novelty_cost, stats, verdicts
from nsbench.analysis.data import METHOD_LABEL, TASK_LABEL, final_per_run, paper_tasks_in, task_label, tasks_in
from nsbench.analysis.pressure import section as pressure_section
from nsbench.core.final import FINAL_DEFINITIONS

# Equivalence margins, declared once: a claim of "no effect" is tested as |difference| < margin,
# the margin a fraction of the task's normalised range (reference - random, aggregates.anchors).
EQUIVALENCE_MARGIN = {"5. AE buffer size": 0.10}

CLAIM_TEXT = {1: "1. Pure novelty with AE beats kNN on HalfCheetah, Hopper and InvertedPendulum.",
              "2a": "2a. NSR methods beat reward-only ES.", "2b": "2b. NSR-AE beats NSR-KNN on three of four tasks.",
              3: "3. Sparse encodings (0.25, 0.5) beat dense (1.0) in most settings."}
CLAIM_SWEEP = {"1": "methods", "2a": "methods", "2b": "methods", "3": "sparsity", "4": "seq_length", "5": "archive_size"}
FAMILIES = ("1 (NS-AE vs NS-KNN, one row per task but InvertedDoublePendulum)",
            "2a (NSR-KNN and NSR-AE vs ES, two rows per task)", "2b (NSR-AE vs NSR-KNN, one row per task)",
            "3 (sparse vs dense, two rows per task)",
            "4 (longest vs shortest L, kNN and AE)", "5 (largest vs smallest archive, kNN and AE)")
COLUMNS = ["comparison", "test", "seeds", "runs", "difference", "ci_low", "ci_high", "p", "p_holm",
           "p_other_way", "p_holm_other_way", "verdict", "seeds_needed"]


def _finals(metrics: pd.DataFrame, keys: list[str], final: str) -> pd.DataFrame:
    return final_per_run(metrics, keys, final) if len(metrics) else pd.DataFrame()


def _table(rows: list[dict], expects: list[str]) -> pd.DataFrame:
    t = verdicts.family(rows, expects).rename(columns={"p_other": "p_other_way"})
    cols = [c for c in COLUMNS if c in t] + [c for c in ("margin", "excluded (not finite)",
                                                         "seeds in one arm only (left out)") if c in t]
    return t[cols]


def claims(methods: pd.DataFrame, sparsity: pd.DataFrame, seq: pd.DataFrame, arch: pd.DataFrame,
           final: str = "paper", scale: pd.DataFrame | None = None, protocol=None) -> list:
    """[(claim text, DataFrame of comparisons)] from the four sweeps' per-generation metrics; each
    table is one Holm family. `scale`: aggregates.anchors (the equivalence margins' unit).
    protocol: the study's (analysis/protocol.py): claims 1-2 are judged by it, against delta."""
    out = []
    fm = _finals(methods, ["env.name", "method.name", "seed"], final)
    if protocol is not None and len(methods):
        declared = methods[methods["seed"].isin(protocol.seeds) & methods["env.name"].isin(protocol.tasks)]
        runs = judged.per_run(declared, protocol.final)
        for claim in ("1", "2a", "2b"):
            if claim in protocol.claims:
                table = judged.family(runs, protocol, claim)
                out.append((CLAIM_TEXT[claim if claim != "1" else 1], judged.three_of_four(table) if claim == "2b"
                            else table))
    elif len(fm):
        tasks = [t for t in paper_tasks_in(methods) if t != "inverted_double_pendulum"]
        rows = [verdicts.compare(fm, {"method.name": "ns_ae"}, {"method.name": "ns_knn"}, ">",
                                 f"{TASK_LABEL.get(t, t)}: NS-AE - NS-KNN", {"env.name": t}, family_size=len(tasks))
                for t in tasks]
        out.append((CLAIM_TEXT[1], _table(rows, [">"] * len(rows))))
        tasks = paper_tasks_in(methods)
        rows = [verdicts.compare(fm, {"method.name": nsr}, {"method.name": "es"}, ">",
                                 f"{TASK_LABEL.get(t, t)}: {METHOD_LABEL[nsr]} - ES", {"env.name": t},
                                 family_size=2 * len(tasks))
                for t in tasks for nsr in ("nsr_knn", "nsr_ae")]
        out.append((CLAIM_TEXT["2a"], _table(rows, [">"] * len(rows))))
        rows = [verdicts.compare(fm, {"method.name": "nsr_ae"}, {"method.name": "nsr_knn"}, ">",
                                 f"{TASK_LABEL.get(t, t)}: NSR-AE - NSR-KNN", {"env.name": t}, family_size=len(tasks))
                for t in tasks]
        out.append((CLAIM_TEXT["2b"], judged.three_of_four(_table(rows, [">"] * len(rows)), "")))
    if not len(methods):
        out += [(CLAIM_TEXT[1], None), (CLAIM_TEXT["2a"], None), (CLAIM_TEXT["2b"], None)]
    if not len(sparsity):
        out.append((CLAIM_TEXT[3], None))
    if len(sparsity):
        fs = _finals(sparsity, ["env.name", "method.name", "novelty.sparsity", "novelty.hidden", "seed"], final)
        pairs = [(t, m) for t in paper_tasks_in(sparsity) for m in ("ns_ae", "nsr_ae")]
        rows = [verdicts.compare(fs, {"novelty.sparsity": [0.25, 0.5]}, {"novelty.sparsity": 1.0}, ">",
                                 f"{TASK_LABEL.get(t, t)}, {METHOD_LABEL[m]}: sparse (0.25, 0.5) - dense (1.0)",
                                 {"env.name": t, "method.name": m}, pooled=("novelty.sparsity", "novelty.hidden"),
                                 family_size=len(pairs))
                for t, m in pairs]
        out.append((CLAIM_TEXT[3], _table(rows, [">"] * len(rows))))
    for text, df, key, name, expect_knn, expect_ae, margin_key in (
            ("4. kNN degrades with longer sequences; AE improves with longer sequences (Hopper).",
             seq, "behavior.length", "L", "<", ">", None),
            ("5. kNN improves with archive size; AE is insensitive to buffer size (Hopper).",
             arch, "novelty.archive_size", "size", ">", "=", "5. AE buffer size")):
        out.append((text, _ablation(df, key, name, expect_knn, expect_ae, final, margin_key, scale) if len(df)
                    else None))
    return out


def margin_of(task: str, key: str, scale: pd.DataFrame | None) -> float:
    """The equivalence margin of a claim on a task, in its return units (NaN, with why, where none:
    the row then says it is not judged and why; the report goes on)."""
    if scale is None or task not in set(scale["task"]):
        return _no_margin(f"no normalisation anchors for {task}")
    row = scale.set_index("task").loc[task]
    if not np.isfinite(row["reference"]):
        return _no_margin(f"{task}: {row['reference from']}")
    return EQUIVALENCE_MARGIN[key] * abs(row["reference"] - row["random"])


class _no_margin(float):
    """NaN that says why there is no margin (a row's verdict reads it)."""

    def __new__(cls, why: str):
        value = super().__new__(cls, float("nan"))
        value.why = why
        return value


def _ablation(metrics: pd.DataFrame, key: str, name: str, expect_knn: str, expect_ae: str,
              final: str = "paper", margin_key: str | None = None, scale: pd.DataFrame | None = None) -> pd.DataFrame:
    """Largest minus smallest value of one ablated key, for kNN and for AE; NS and NSR pooled per seed."""
    f = final_per_run(metrics, ["env.name", "novelty.kind", "method.name", key, "seed"], final)
    values = sorted(f[key].unique())
    hi, lo = values[-1], values[0]
    rows, expects = [], []
    for kind, kind_label, expect in (("knn", "kNN", expect_knn), ("ae", "AE", expect_ae)):
        margin = margin_of(tasks_in(f)[0], margin_key, scale) if expect == "=" else None
        rows.append(verdicts.compare(f, {key: hi}, {key: lo}, expect, f"{kind_label}: {name}={hi:g} - {name}={lo:g}",
                                     {"novelty.kind": kind}, pooled=("method.name",), margin=margin, family_size=2))
        expects.append(expect)
    return _table(rows, expects)


def side_by_side(claims_by_variant: dict) -> pd.DataFrame:
    """Every comparison's verdict under each variant (where both were run)."""
    frames = []
    for variant, tables in claims_by_variant.items():
        for text, table in tables:
            if table is not None and len(table):
                frames.append(table.assign(claim=text.split(".")[0], variant=variant)[
                    ["claim", "comparison", "variant", "difference", "verdict"]])
    if not frames:
        return pd.DataFrame()
    long = pd.concat(frames, ignore_index=True)
    wide = long.pivot_table(index=["claim", "comparison"], columns="variant", values="verdict", aggfunc="first")
    return wide.reset_index().rename_axis(columns=None)


def aggregate(methods: pd.DataFrame, final: str = "paper") -> pd.DataFrame:
    """Per task and method: seeds, mean with its t interval (the claims' intervals), IQM where
    there are at least 4 seeds (below, the trimmed mean is the mean: "-")."""
    fm = final_per_run(methods, ["env.name", "method.name", "seed"], final)
    rows = []
    for (t, m), g in fm.groupby(["env.name", "method.name"]):
        x = g["final"].to_numpy(np.float64)
        x = x[np.isfinite(x)]
        mean, lo, hi = stats.paired_t_ci(x)
        rows.append({"task": task_label(t), "method": METHOD_LABEL.get(m, m), "seeds": len(x),
                     "mean": mean, "ci_low": lo, "ci_high": hi, "iqm": stats.iqm(x) if len(x) >= 4 else "-"})
    return pd.DataFrame(rows)


def render(budget: str, claim_tables: list, agg: pd.DataFrame | None, cost: pd.DataFrame | None,
           cost_source: str = "bench/novelty.json", final: str = "paper", variant: str = "paper",
           bias: pd.DataFrame | None = None, grid: pd.DataFrame | None = None, aggregate=None,
           both: pd.DataFrame | None = None, coverage: pd.DataFrame | None = None,
           scale: pd.DataFrame | None = None, walker2d: tuple | None = None,
           conjectures: tuple | None = None, tuning: tuple | None = None, left_out=(),
           pressure: pd.DataFrame | None = None, kernels: pd.DataFrame | None = None, protocol=None) -> str:
    """left_out: claims' sweeps the budget does not define (budget.sweeps) and nobody ran at it.
    protocol: the study's (analysis/protocol.py), by which claims 1-2 were judged."""
    lines = ["# nsbench: the paper's claims, tested", "",
             f"Budget: `{budget}`, variant `{variant}`. Final performance = {FINAL_DEFINITIONS[final]}.", "",
             "How a verdict is reached (analysis/verdicts.py)" + (": claims 1, 2a and 2b by the study's protocol, "
                                                                  "against delta (the next section); the rest, and "
                                                                  "claims 1-2 of a budget without a protocol, thus:"
                                                                  if protocol is not None else ":"), "",
             "- **The seed is the unit.** Each arm's runs are averaged per seed over the configurations a claim "
             "pools (layouts in claim 3, NS and NSR in claims 4-5), so `seeds` counts independent replicates and "
             f"`runs` the runs behind them. A verdict needs {stats.MIN_SEEDS} seeds per arm; below, *too few seeds*. "
             "A seed with a run whose final performance is not finite is left out whole, its run named.",
             "- **How many seeds can decide a family.** With n paired seeds the exact test's smallest one-sided p "
             "is 2^-n, and Holm multiplies the smallest by the family's size m: 5 seeds can decide a family of 1, "
             "6 a family of up to 3, 7 up to 6, 8 up to 12. Below that every row of the family is *inconclusive* "
             "whatever the data, and `seeds_needed` says how many would do.",
             "- **Paired where seeds are shared.** Every method of a sweep runs each seed from the same initial "
             "policy and noise, so arms with the same seeds are compared seed by seed: the p-value is the exact "
             "sign-flip permutation test of the per-seed differences (all 2^n flips), the interval the paired t "
             "interval. Arms without shared seeds: the exact relabelling permutation test, Welch's interval. Where "
             f"every pair is identical the row says *{verdicts.IDENTICAL}*.",
             "- **Directional claims are tested one-sided** in the claimed direction (`p`); *holds* when its "
             "Holm-adjusted p (`p_holm`) is below 0.05, *fails* when the one-sided test the other way is "
             "(`p_other_way`, adjusted `p_holm_other_way`), else *inconclusive*. Each direction is controlled at 5% "
             "family-wise: a wrong *holds* happens at most 5% of the time; where the true difference is 0, a verdict "
             "of either kind at most 10%. **Equivalence claims** (\"insensitive\") get two one-sided tests against "
             "a margin (TOST): *equivalent within +-m*, *different*, or *not shown equivalent*.",
             "- **Families.** Holm-Bonferroni within each claim's table: " + "; ".join(FAMILIES) + ". A row "
             "without data still counts in its family's size (as p = 1), so a partial report decides no row "
             "the complete family could not.",
             "- **What claim 2's rows test.** The paper says NSR \"perform[s] better than ES and speed[s] up learning "
             "in almost [all] tasks\" and NSR-AE \"performed equally well in the other tasks\". Each row tests one "
             "task's final performance; the speed of learning is read from Fig 2's curves only, and \"equally well\" "
             "is not tested (an equivalence test needs a margin, which the paper does not give).",
             "- **`seeds_needed`**: seeds per arm for 80% power at the family's Bonferroni alpha (one-sided, "
             "noncentral t), if the effect and spread are what was measured here, and at least as many as the exact "
             "test needs to reach that alpha at all; in brackets, the range from the spread's own 95% interval. "
             "From fewer than 5 seeds it is rough.",
             "- **What the tests and intervals promise.** The permutation p-values are exact under their null, "
             "whatever the distribution: paired rows, that each seed's difference is symmetric about 0 (as when "
             "the two methods are exchangeable within a seed); unpaired rows, that the arms are exchangeable "
             "(tests/analysis/test_verdicts.py simulates normal, heavy-tailed and two-valued arms); for a "
             "difference of means between arms of different shapes they are approximate (an arm that solves a "
             "task in 20% of its seeds against one of the same mean that never does: rejected about 30% of the "
             "time at 5 seeds). The intervals are unadjusted 95% t intervals of the effect's size, not the test: "
             "a row can exclude 0 and still be *inconclusive* after Holm, or include 0 and still get a verdict "
             "(the test is the sign-flip test, not the interval), and where a task is solved by a few seeds "
             "only (a two-valued outcome) they cover far less than 95% at 3-5 seeds.", ""]
    if protocol is not None:
        lines += judged.section(protocol, _md)
    if scale is not None and len(scale):
        lines += ["Normalised scores (aggregates, equivalence margins) put every task on one scale: "
                  "(final - random) / (reference - random), with these anchors. \"random\" is the mean generation-0 "
                  "centre of the runs this report reads, so normalised scores compare within one report, not across "
                  "budgets:", "",
                  _md(scale.assign(task=scale["task"].map(task_label))), ""]
    if coverage is not None and len(coverage):
        lines += ["## The results this report read", "", _md(coverage), ""]
        if kernels is not None and len(kernels):
            lines += ["The floating-point kernels they were computed with (`run.json`'s `kernels`; "
                      "docs/manual/reliability.md, \"What is promised across machines\"): *pinned* runs give the same "
                      "numbers on every x86-64 machine with AVX2 and FMA; *native* ones only where the kernels "
                      "match, and `python -m nsbench.launch.replay` says which agree on yours.", "", _md(kernels), ""]
        short = coverage[coverage["status"] != "complete"]
        if len(short):
            lines += [f"**Partial report**: {', '.join(short['sweep'])} "
                      f"{'is' if len(short) == 1 else 'are'} not complete, so the claims drawn from "
                      f"{'it' if len(short) == 1 else 'them'} are missing or rest on fewer runs than the sweep "
                      "defines. Re-running the same `make report` runs only what is missing.", ""]
    if left_out:
        lines += [f"Budget `{budget}` does not define the {', '.join(left_out)} sweeps (`budget.sweeps`, conf/budget/"
                  f"{budget}.yaml), so this report judges the claims drawn from the sweeps above, and claim 6.", ""]
    for text, table in claim_tables:
        sweep = CLAIM_SWEEP.get(text.split(".")[0])
        lines += [f"## {text}", "", _md(table) if table is not None else
                  f"_Not part of budget `{budget}`: it does not define the {sweep} sweep._" if sweep in left_out else
                  "_Not run: none of its sweep's runs are in these results (the coverage table above)._", ""]
    lines += novelty_cost.section(cost, cost_source, _md)
    if agg is not None and len(agg):
        lines += ["## Final performance per task and method", "",
                  "Mean over seeds with its 95% t interval (the claims' intervals); IQM from 4 seeds on.", "",
                  _md(agg), ""]
    lines += pressure_section(pressure, _md)
    if both is not None and len(both):
        lines += ["## The paper's text and the authors' code, side by side", "",
                  "Each comparison's verdict with `variant=paper` and with `variant=authors` (docs/manual/replica.md, "
                  "\"The paper's text and the authors' code\"): a claim that holds under one only depends on that behaviour.", "",
                  _md(both), ""]
    if aggregate is not None and len(aggregate[0]):
        lines += ["## Aggregates across tasks and seeds (rliable's estimators)", "",
                  "Normalised final performance (the anchors above), IQM and mean with stratified-bootstrap 95% "
                  "intervals over the seeds every method ran on every task, and the probability of improvement in "
                  "its paired form (seed against seed, seeds resampled jointly: every method ran the same seeds) "
                  "(analysis/aggregates.py; `make fig-aggregate` draws them with performance profiles).", "",
                  _md(aggregate[0]), "", _md(aggregate[1]), ""]
        if len(aggregate) > 2 and aggregate[2]:
            lines += ["Left out (a method lacks the task): " + ", ".join(f"{METHOD_LABEL.get(m, m)} on "
                                                                         f"{TASK_LABEL.get(t, t)}" for m, t in aggregate[2])
                      + ".", ""]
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
    if walker2d is not None:  # claims 1-2 where the paper did not look (analysis/walker2d.py)
        from nsbench.analysis.walker2d import section

        lines += section(*walker2d, _md)
    from nsbench.analysis import conjectures as conj  # beyond the paper's own comparisons
    from nsbench.analysis import equal_tuning

    return "\n".join(lines + equal_tuning.section(tuning, _md) + conj.section(conjectures, _md))


def _md(df: pd.DataFrame) -> str:
    if df is None or df.empty:
        return "_no runs_"
    cols = list(df.columns)
    def fmt(v):
        if isinstance(v, (float, np.floating)):
            return "-" if np.isnan(v) else f"{v:.4g}"
        return "-" if v is None else str(v)
    out = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    out += ["| " + " | ".join(fmt(v) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join(out)
