"""Selection bias: how much picking the best of many configurations moves a figure's number,
in the authors' runs (their AE methods had 12-36 configurations, ES and kNN one or two) and in
nsbench's own AE grid (the sparsity sweep)."""

from __future__ import annotations

import pandas as pd
from nsbench.analysis.data import METHOD_LABEL, TASK_LABEL, final_per_run, task_label, tasks_in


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
            rows.append({"task": task_label(task), "comparison": f"{METHOD_LABEL[ae]} - {METHOD_LABEL[knn]}",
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
