"""Does nsbench reproduce the reference code? For ES and NSR-AE on every task: the
50-generation trailing mean of the centre's return (the score the authors logged) of nsbench's `variant=paper` runs, its `variant=authors` runs, and the authors'
own logged runs of the matching configuration (analysis/reference/validation.csv.gz), each as
the mean over runs with the min-max band, against the authors' iteration (the updates the logged
centre has had: nsbench.core.final.updates_done). The table gives them at the checkpoint iterations, with
each source's runs, whether the mean lies in the logged runs' range, the ratio of means and a rank
test against the logged runs.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from nsbench.analysis import plots
from nsbench.analysis.data import (
    METHOD_LABEL,
    TASK_LABEL,
    validation_reference,
    variant_of,
)
from nsbench.core.final import trailing_mean, updates_done

SWEEPS = ["validate_pendulum", "validate_locomotion", "validate_double_pendulum"]
CHECKPOINTS = {"inverted_pendulum": (100, 200, 300), "inverted_double_pendulum": (100, 250), "half_cheetah": (100, 250),
               "hopper": (100, 250)}
METHODS = ["es", "nsr_ae"]
SOURCES = {"paper": ("nsbench, variant=paper", "tab:blue", "-"), "authors": ("nsbench, variant=authors", "tab:red", "-"),
           "logs": ("authors' logged runs (gym v2)", "k", "--")}


def reference():
    return validation_reference()


def iterations(metrics: pd.DataFrame) -> pd.Series:
    """Each row's authors' iteration: the updates its logged centre has had (nsbench.core.final.updates_done)."""
    order = metrics["es.centre_eval"].fillna("with_population") if "es.centre_eval" in metrics \
        else pd.Series("with_population", index=metrics.index)
    return pd.Series([updates_done(g, c) for g, c in zip(metrics["generation"], order)], index=metrics.index)


def _curves(metrics: pd.DataFrame) -> dict:
    """(task, method, source) -> (iterations, runs x iterations) of trailing means."""
    out = {}
    m = metrics.assign(variant=variant_of(metrics), iteration=iterations(metrics))
    for (task, method, variant), g in m.groupby(["env.name", "method.name", "variant"]):
        wide = g.pivot_table(index="run_dir", columns="iteration", values="centre_return")
        out[(task, method, variant)] = (wide.columns.to_numpy(),
                                        np.stack([trailing_mean(r) for r in wide.to_numpy()]))
    return out


def _logged(ref: pd.DataFrame) -> dict:
    out = {}
    for (task, method), g in ref.groupby(["env", "method"]):
        wide = g.pivot_table(index="run_dir", columns="iteration", values="ret")
        out[(task, method, "logs")] = (wide.columns.to_numpy(), wide.to_numpy())
    return out


def make(metrics, reference=None):
    ref = validation_reference() if reference is None else reference
    ours = _curves(metrics)
    panels = [(t, m) for t in CHECKPOINTS for m in METHODS if any(k[:2] == (t, m) for k in ours)]
    curves = {**ours, **_logged(ref)}
    fig, axes = plots.grid(len(panels), columns=len(METHODS))
    rows = []
    for i, (task, method) in enumerate(panels):
        ax = axes[i]
        last = max((curves[k][0].max() for k in curves if k[:2] == (task, method) and k[2] != "logs"), default=0)
        bands = []
        for source, (label, color, style) in SOURCES.items():
            if (task, method, source) not in curves:
                continue
            its, runs = curves[(task, method, source)]
            keep = its <= max(last, 1)
            its, runs = its[keep], runs[:, keep]
            ax.plot(its, runs.mean(0), color=color, linestyle=style, label=f"{label} (n={len(runs)})")
            bands.append((its, runs.min(0), runs.max(0), color))
            for c in CHECKPOINTS[task]:
                hit = np.flatnonzero(its == c)
                if not hit.size:  # this source's runs stop before the checkpoint: no row, not a nearby one
                    continue
                at = int(hit[0])
                rows.append({"env": task, "method": method, "source": source, "iteration": c,
                             "n_runs": len(runs), "mean": runs[:, at].mean(),
                             "min": runs[:, at].min(), "max": runs[:, at].max(),
                             "runs": ";".join(f"{v:.1f}" for v in np.sort(runs[:, at]))})
        plots.draw_bands(ax, bands)
        ax.set_title(f"{TASK_LABEL.get(task, task)}, {METHOD_LABEL.get(method, method)}")
        ax.set_xlabel("the authors' iteration (ES updates)")
        ax.set_ylabel("return, 50-generation trailing mean")
    if panels:  # one legend for every panel, under them: inside, it covered the curves
        handles, labels = axes[0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    fig.suptitle("Does nsbench reproduce the reference code? Mean over runs, band: min-max over runs", fontsize=10)
    fig.tight_layout(rect=(0, 0.03, 1, 0.97))
    return fig, rank_test(inside_logs_range(pd.DataFrame(rows)))


def inside_logs_range(table: pd.DataFrame) -> pd.DataFrame:
    """Each nsbench row with `in_logs_range`: whether its mean lies within the min-max of the
    authors' logged runs at the same task, method and iteration (empty where they logged none)."""
    if table.empty:
        return table.assign(in_logs_range=pd.Series(dtype=object))
    logs = table[table["source"] == "logs"].set_index(["env", "method", "iteration"])[["min", "max"]]
    keys = list(zip(table["env"], table["method"], table["iteration"]))
    flags = []
    for key, source, mean in zip(keys, table["source"], table["mean"]):
        if source == "logs" or key not in logs.index:
            flags.append("")
        else:
            lo, hi = logs.loc[key, "min"], logs.loc[key, "max"]
            flags.append("yes" if lo <= mean <= hi else "no")
    return table.assign(in_logs_range=flags)


def rank_test(table: pd.DataFrame) -> pd.DataFrame:
    """Each nsbench row with `ratio_to_logs` (its mean over the logged runs' mean) and `mw_p`, the
    two-sided Mann-Whitney U test of its runs against the logged runs at the same task, method and
    iteration (scipy's choice of exact or normal; uncorrected: one test per cell, read as a guide).
    `runs` holds each source's values, sorted, so every number of the README's text can be checked."""
    from scipy.stats import mannwhitneyu

    if table.empty:
        return table.assign(ratio_to_logs=pd.Series(dtype=float), mw_p=pd.Series(dtype=float))
    values = {k: np.array([float(v) for v in r.split(";")]) for k, r in
              zip(zip(table["env"], table["method"], table["iteration"], table["source"]), table["runs"])}
    ratios, ps = [], []
    for key in zip(table["env"], table["method"], table["iteration"], table["source"]):
        logs = values.get((*key[:3], "logs"))
        if key[3] == "logs" or logs is None:
            ratios.append(np.nan)
            ps.append(np.nan)
            continue
        ours = values[key]
        ratios.append(ours.mean() / logs.mean())
        ps.append(mannwhitneyu(ours, logs, alternative="two-sided").pvalue if len(ours) > 1 else np.nan)
    return table.assign(ratio_to_logs=np.round(ratios, 3), mw_p=np.round(ps, 4))
