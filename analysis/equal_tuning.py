"""Equal tuning budgets (make tune, make tuned; nsbench/launch/tuning.py): every method tuned by Optuna
with the same number of trials on the tuning seed 1000, its best configuration then run on the
evaluation seeds 0-4, which no trial saw. Here: the tuning curves (best so far against trials),
each method's chosen configuration, and the paper's claims 1, 2a and 2b on the tuned task,
tuned against tuned, beside the same claims on the untuned runs of the methods sweep (the paper's
settings), with the report's statistics (verdicts.py: paired by seed, Holm within each claim).
"""

from __future__ import annotations

import pandas as pd

from nsbench.analysis import verdicts
from nsbench.analysis.data import METHOD_LABEL, PAPER_METHODS, final_per_run
from nsbench.results.studies import trials_table

TUNE, TUNED = "tune", "tuned"  # sweeps/tune/<budget>/<env>/<method>: the studies; sweeps/tuned/...: the evaluations
COMPARISONS = (("1", "ns_ae", "ns_knn"), ("2a", "nsr_knn", "es"), ("2a", "nsr_ae", "es"), ("2b", "nsr_ae", "nsr_knn"))
EVALUATION_SEEDS = 5


def studies(source, budget: str) -> dict:
    """{(env, method): the study's finished trials in order} for every study the source holds."""
    out = {}
    for folder in source.study_folders(budget):
        env, method = folder.split("/")[-2:]
        record = source.study(folder)
        if record:
            out[(env, method)] = record
    return out


def curves(found: dict) -> pd.DataFrame:
    """One row per (env, method, trial): its value and the best so far."""
    frames = [trials_table(record).assign(env=env, method=method) for (env, method), record in found.items()]
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()


def chosen(found: dict) -> pd.DataFrame:
    """Per env and method: trials, the best trial's value and its configuration."""
    rows = []
    for (env, method), record in sorted(found.items()):
        best = max(record, key=lambda t: t["value"])  # the first of equal values, as nsbench.launch.tuning picks it
        rows.append({"task": env, "method": METHOD_LABEL.get(method, method), "trials": len(record),
                     "best trial": best["number"], "objective (seed 1000)": best["value"],
                     "configuration": " ".join(f"{k}={_short(v)}" for k, v in best["params"].items())})
    return pd.DataFrame(rows)


def _short(v) -> str:
    return f"{v:.3g}" if isinstance(v, float) else str(v)


def incomplete(source, budget: str) -> list[str]:
    """What keeps the figure and section from being whole: a task with a method untuned, unequal
    trial counts, or a tuned method without its evaluation runs on every seed."""
    found = studies(source, budget)
    if not found:
        return [f"sweeps/{TUNE}/{budget}: no study"]
    short = []
    for env in sorted({e for e, _ in found}):
        counts = {m: len(found[(env, m)]) for m in PAPER_METHODS if (env, m) in found}
        if len(counts) < len(PAPER_METHODS) or len(set(counts.values())) > 1:
            short.append(f"{env}: trials per method {counts}")
        runs = source.runs(TUNED, budget)
        for m in counts:
            seeds = runs[(runs["env.name"] == env) & (runs["method.name"] == m)]["seed"].nunique() if len(runs) else 0
            if seeds < EVALUATION_SEEDS:
                short.append(f"sweeps/{TUNED}/{budget}/{env}/{m}: {seeds} of {EVALUATION_SEEDS} evaluation seeds")
    return short


def claims(tuned: pd.DataFrame, untuned: pd.DataFrame, final: str = "paper") -> pd.DataFrame:
    """Claims 1, 2a, 2b per tuned task: tuned against tuned (evaluation seeds), and the untuned
    methods sweep's runs of that task, each with Holm within each claim."""
    tables = []
    for env in sorted(tuned["env.name"].unique()) if len(tuned) else []:
        for label, runs in (("tuned", tuned), ("untuned", untuned)):
            runs = runs[runs["env.name"] == env] if len(runs) else runs
            if not len(runs):
                continue
            f = final_per_run(runs, ["env.name", "method.name", "seed"], final)
            t = verdicts.claim_families(f, COMPARISONS, lambda a, b: f"{METHOD_LABEL[a]} - {METHOD_LABEL[b]}")
            t.insert(0, "task", env)
            t.insert(1, "settings", label)
            tables.append(t)
    return pd.concat(tables, ignore_index=True) if tables else pd.DataFrame()


COLUMNS = ["task", "settings", "claim", "comparison", "seeds", "difference", "ci_low", "ci_high", "p", "p_holm",
           "p_other_way", "p_holm_other_way", "verdict", "seeds_needed"]


def section(tuning: tuple | None, md) -> list[str]:
    """The report's section from (chosen, claims, what is incomplete), or a line saying nothing was tuned."""
    lines = ["## Equal tuning budgets", ""]
    if tuning is None:
        return lines + ["_Not run: no tuning study at this budget (`make tune TASK=hopper TRIALS=12`, then "
                        "`make tuned`)._", ""]
    picked, table, missing = tuning
    lines += [f"_Incomplete, so rows without data say *no data*: {'; '.join(missing)}._", ""] if missing else []
    return lines + [
        "The paper compares each method at the settings its authors chose, with 1 configuration for ES, 1-2 for "
        "kNN and 12-36 for each AE method (the selection-bias tables above). Here every method was tuned by "
        "Optuna (TPE, seeded; TPE draws its first `hydra.sweeper.startup_trials` trials, 10 unless set, "
        "at random, so a study of 12 trials is mostly random search) with the same number of trials on the "
        "tuning seed 1000, and its best "
        "configuration run on the evaluation seeds 0-4, which no trial used (`make tune`, `make tuned`; the "
        "search spaces and their reasons: conf/tune/space/). The chosen configurations:", "",
        md(picked), "",
        "Claims 1, 2a and 2b on the tuned task, tuned against tuned, beside the same claims on the methods "
        "sweep's untuned runs of that task (paired by seed, Holm within each claim and settings):", "",
        md(table[[c for c in COLUMNS if c in table]]), ""]
