"""Walker2d, the task the paper did not show: claims 1 and 2 tested on the authors' own Walker2d
runs (analysis/reference/walker2d_finals.csv: 200 runs, 2000 iterations, 5 or 10 per configuration)
and on nsbench's Walker2d runs of the methods sweep, with the report's statistics (verdicts.py).

The authors ran each AE method in 9 or 18 configurations (effective settings: 9 of them filed in
two folders, 10 runs each) and ES and kNN in one or two, so each claim is judged twice: by each
method's best configuration (what a figure of theirs would have shown) and by its median one (the
upper median: the ((n-1)//2 + 1)-th best of n, so a method with one or two configurations is
judged by its best either way). Their runs are unseeded, so the arms
are independent samples (exact relabelling test), never paired.
"""

from __future__ import annotations

import pandas as pd
from nsbench.analysis import verdicts
from nsbench.analysis.data import METHOD_LABEL, PAPER_METHODS, REFERENCE, final_per_run

TASK = "walker2d"
# (family, a, b): the report's claims 1, 2a and 2b, each a Holm family here as in the report
COMPARISONS = (("1", "ns_ae", "ns_knn"), ("2a", "nsr_knn", "es"), ("2a", "nsr_ae", "es"), ("2b", "nsr_ae", "nsr_knn"))
SELECTIONS = ("best", "median")
FINAL_TEXT = ("the authors' logged score at iteration 2000 (the 50-iteration trailing mean of one stochastic "
              "episode per update)")


def authors_finals() -> pd.DataFrame:
    return pd.read_csv(REFERENCE / f"{TASK}_finals.csv")


def chosen(finals: pd.DataFrame, method: str, selection: str) -> pd.DataFrame:
    """The runs of the method's best, or upper-median, configuration by mean final score."""
    means = finals[finals["method"] == method].groupby("configuration")["final"].mean()
    order = means.sort_values(ascending=False, kind="stable").index
    pick = order[0] if selection == "best" else order[(len(order) - 1) // 2]
    return finals[(finals["method"] == method) & (finals["configuration"] == pick)]


def _families(finals: pd.DataFrame, label) -> pd.DataFrame:
    """One table: every comparison, Holm within its family (claims 1, 2a, 2b)."""
    return verdicts.claim_families(finals, COMPARISONS, label)


def authors_table(finals: pd.DataFrame | None = None) -> pd.DataFrame:
    """Claims 1-2 on the authors' Walker2d runs, by the best and by the median configuration."""
    finals = authors_finals() if finals is None else finals
    tables = []
    for selection in SELECTIONS:
        runs = pd.concat([chosen(finals, m, selection) for m in PAPER_METHODS], ignore_index=True)
        # unseeded runs: each its own 'seed', so no two arms pair
        runs = runs.assign(**{"method.name": runs["method"], "seed": runs["run_dir"]})
        t = _families(runs, lambda a, b: f"{METHOD_LABEL[a]} - {METHOD_LABEL[b]}")
        configs = finals.groupby("method")["configuration"].nunique()
        t.insert(1, "configuration", selection)
        t.insert(2, "configurations", [f"{configs[a]} vs {configs[b]}" for _, a, b in COMPARISONS])
        tables.append(t)
    return pd.concat(tables, ignore_index=True)


def nsbench_table(methods: pd.DataFrame, final: str = "paper") -> pd.DataFrame | None:
    """Claims 1-2 on nsbench's Walker2d runs of the methods sweep (paired by seed), or None."""
    runs = methods[methods["env.name"] == TASK] if len(methods) else methods
    if not len(runs):
        return None
    finals = final_per_run(runs, ["env.name", "method.name", "seed"], final)
    return _families(finals, lambda a, b: f"{METHOD_LABEL[a]} - {METHOD_LABEL[b]}")


WALKER2D_COLUMNS = ["claim", "configuration", "configurations", "comparison", "test", "seeds", "difference", "ci_low",
                    "ci_high", "p", "p_holm", "p_other_way", "p_holm_other_way", "verdict", "seeds_needed"]


def section(authors: pd.DataFrame, ours: pd.DataFrame | None, md) -> list[str]:
    """The report's section: the authors' table, then nsbench's (md: the report's table writer)."""
    lines = ["## Walker2d: the task the paper did not show", "",
             "The authors ran a full Walker2d-v2 grid (2000 iterations, 5 runs per configuration, 10 for the 9 AE "
             "settings they filed in two folders) that the paper leaves out. Claims 1 (NS-AE > NS-KNN), 2a (NSR-KNN "
             "and NSR-AE > ES) and 2b (NSR-AE > NSR-KNN) tested on those runs, Holm within each claim on Walker2d "
             "alone (families of 1, 2 and 1; the best and the median rows apart): final = " + FINAL_TEXT + ". "
             "Their runs are unseeded, so each row compares two independent samples. *best*: each method's best "
             "configuration, what a figure of theirs would have shown (an AE method's best of 9 or 18 against "
             "kNN's one or two is a biased comparison: the selection-bias table above); *median*: each method's "
             "upper-median configuration (the best for a method with one or two; a configuration, where the "
             "selection-bias table takes the median of the configurations' means, so the two differ a little).", "",
             md(authors[[c for c in WALKER2D_COLUMNS if c in authors]]), ""]
    if ours is None:
        lines += ["nsbench's own Walker2d runs: _not run: the methods sweep holds no Walker2d run at this budget "
                  "(`make sweep-methods` runs them where `budget.extra_envs` names walker2d, as quick and paper do)._", ""]
    else:
        lines += ["nsbench's own Walker2d runs (the methods sweep, paired by seed, final as in the claims above):", "",
                  md(ours[[c for c in WALKER2D_COLUMNS if c in ours]]), ""]
    return lines
