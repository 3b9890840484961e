"""Aggregate figure (rliable's estimators, analysis/aggregates.py): IQM and mean of normalised
final performance across tasks and seeds with stratified-bootstrap 95% intervals, and the
performance profiles, per method, from the methods sweep."""

from __future__ import annotations

import numpy as np
import pandas as pd

from nsbench.analysis import aggregates, plots
from nsbench.analysis.data import (METHOD_COLOR, METHOD_LABEL, final_per_run, paper_tasks_in, reference_configurations,
                                   task_label)

SWEEPS = ["methods"]
PAIRS = [("ns_ae", "ns_knn"), ("nsr_ae", "nsr_knn"), ("nsr_ae", "es"), ("nsr_knn", "es")]


def scores(metrics: pd.DataFrame, final: str = "paper"):
    """Normalised (seeds, tasks) score matrices per method (aggregates.anchors: one scale), the
    tasks they cover, and the (method, task) pairs left out."""
    metrics = metrics[metrics["env.name"].isin(paper_tasks_in(metrics))]  # the paper's tasks: Walker2d apart
    finals = final_per_run(metrics, ["env.name", "method.name", "seed"], final)
    anchor = aggregates.anchors(metrics, reference_configurations()).set_index("task")
    return aggregates.normalised_matrices(finals, anchor["random"].to_dict(), anchor["reference"].to_dict())


def tables(metrics: pd.DataFrame, final: str = "paper") -> tuple[pd.DataFrame, pd.DataFrame, list]:
    """(IQM and mean per method with intervals, P(X > Y) per pair with intervals, the (method,
    task) pairs left out because a method lacks the task). Every method ran the same seeds, so
    P(X > Y) is the paired form: seed against seed, resampled jointly."""
    mats, tasks, missing = scores(metrics, final)
    rows = []
    for m, s in mats.items():
        if s.size == 0:
            continue
        for name, fn in (("IQM", aggregates.iqm), ("mean", aggregates.mean)):
            est, lo, hi = aggregates.interval(fn, s)
            rows.append({"method": METHOD_LABEL.get(m, m), "statistic": name, "estimate": est, "ci_low": lo,
                         "ci_high": hi, "seeds": s.shape[0], "tasks": len(tasks)})
    pairs = []
    for x, y in PAIRS:
        if x in mats and y in mats and mats[x].size and mats[y].size:
            est, lo, hi = aggregates.paired_interval(aggregates.paired_probability_of_improvement, mats[x], mats[y])
            pairs.append({"comparison": f"P({METHOD_LABEL[x]} > {METHOD_LABEL[y]})", "estimate": est, "ci_low": lo,
                          "ci_high": hi})
    return pd.DataFrame(rows), pd.DataFrame(pairs), missing


def make(metrics, reference=None, final="paper"):
    mats, tasks, _ = scores(metrics, final)
    agg, _, _ = tables(metrics, final)
    fig, (left, right) = plots.grid(2, width=5.0)
    iq = agg[agg["statistic"] == "IQM"].reset_index(drop=True)
    for i, r in iq.iterrows():
        left.errorbar(r["estimate"], i, xerr=[[r["estimate"] - r["ci_low"]], [r["ci_high"] - r["estimate"]]],
                      fmt="o", color="k", capsize=3)
    left.set_yticks(range(len(iq)))
    left.set_yticklabels(iq["method"])
    left.set_xlabel("IQM of normalised final performance\n(random = 0; 1 = the authors' ES at the end of their runs)")
    left.set_title("IQM, stratified-bootstrap 95% interval")
    # tau up to the best run (at least 1, the authors' ES): a fixed 2.0 left half the axis empty
    top = max([1.0] + [float(np.nanmax(s)) for s in mats.values() if s.size and np.isfinite(s).any()])
    taus = np.linspace(-0.5, 1.05 * top, 101)
    for m, s in mats.items():
        if s.size:
            share, _, _ = aggregates.performance_profile(s, taus)
            right.plot(taus, share, color=METHOD_COLOR.get(m), label=METHOD_LABEL.get(m, m))
    right.set_xlabel("normalised score tau")
    right.set_ylabel("fraction of runs with score > tau")
    # no bands: five overlapping translucent ones mixed into colours no method has
    right.set_title("performance profiles\n(their bootstrap bands overlap: not drawn)", fontsize=10)
    right.legend(fontsize=7, **plots.BELOW(len(mats)))  # below: inside, it sat on the curves
    fig.suptitle(f"Aggregates over {len(tasks)} tasks ({', '.join(map(task_label, tasks))}); rliable's estimators; "
                 "a line not seen lies under another's", fontsize=9)
    fig.tight_layout()
    return fig, agg
