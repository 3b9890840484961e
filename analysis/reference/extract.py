"""Regenerate this folder's small extracts from the full reference data in ../shared/reference.

  python -m nsbench.analysis.reference.extract /path/to/shared/reference

curves.csv.gz: learning curves of the best configuration per (task, method) of the authors'
main runs (the configuration the paper's plots would show), every 10th iteration.
configurations.csv: per (task, method) of the authors' main runs, how many configurations they
ran and the final mean of the best and of the median one (the selection bias of the figures).
validation.csv.gz: for `make fig-validate`, the authors' runs of the configurations nsbench's
defaults match (ES; NSR-AE with one hidden layer of 100, sparsity 0.25, 5 passes per
iteration, delta_w 0.05) on every task, iterations <= 300.
settings.csv: per task, whether the authors' main runs used a stochastic policy (the
stochastic_effective column: what their trainer read), which variant=authors must compose.
walker2d_finals.csv: every main Walker2d run's logged score at iteration 2000 and its
configuration: the task the paper did not show, for the report's "Walker2d" section.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

HERE = Path(__file__).resolve().parent
TASKS = {"InvertedPendulum": "inverted_pendulum", "InvertedDoublePendulum": "inverted_double_pendulum",
         "HalfCheetah": "half_cheetah", "Hopper": "hopper", "Walker2d": "walker2d"}
METHODS = {"ES": "es", "NS-KNN": "ns_knn", "NS-AE": "ns_ae", "NSR-KNN": "nsr_knn", "NSR-AE": "nsr_ae"}


# Columns that name where or how a run was filed, not what it computed: one setting run from two
# folders (9 of the authors' Walker2d AE settings were) is one configuration of 10 runs.
NOT_SETTINGS = {"source", "method_folder", "stochastic_cfg", "n_workers", "log_every"}
SUMMARY_STATS = {"n_runs", "n_runs_no_data", "final_iteration", "final_source", "final_mean", "final_sd", "final_min",
                 "final_max", "mean_at_25pct", "mean_at_50pct", "mean_at_100pct", "run_dirs"}


def pooled(summary: pd.DataFrame) -> pd.DataFrame:
    """One row per (task, method, effective setting) of the main runs: the folders' rows of one
    setting pooled (means weighted by their runs), with every (folder, run) pair it holds."""
    main_ = summary[(summary.source == "main") & summary.env.isin(TASKS)]
    setting = [c for c in main_.columns if c not in NOT_SETTINGS | SUMMARY_STATS]
    rows = []
    for _, g in main_.groupby(setting, dropna=False, sort=True):
        w = g.n_runs.to_numpy(float)
        row = {"env": g.env.iloc[0], "method": g.method.iloc[0], "n_runs": int(w.sum()),
               "members": [(f, r) for f, dirs in zip(g.method_folder, g.run_dirs) for r in str(dirs).split(";")],
               "stochastic_effective": g.stochastic_effective.iloc[0]}
        for stat in ("final_mean", "mean_at_50pct", "mean_at_25pct"):
            row[stat] = float((g[stat].to_numpy(float) * w).sum() / w.sum())
        rows.append(row)
    return pd.DataFrame(rows)


def main(src: Path) -> None:
    summary = pooled(pd.read_csv(src / "paper_summary.csv"))
    runs = pd.read_csv(src / "paper_runs.csv.gz", low_memory=False)
    best = (summary.sort_values(["final_mean", "mean_at_50pct", "mean_at_25pct"], ascending=False, kind="stable")
            .groupby(["env", "method"]).head(1))
    best_dirs = {(row.env, row.method, folder, run) for row in best.itertuples() for folder, run in row.members}
    key = list(zip(runs.env, runs.method, runs.method_folder, runs.run.astype(str)))
    mask = pd.Series([k in best_dirs for k in key], index=runs.index)
    curves = runs[mask & (runs.source == "main")][["env", "method", "run_dir", "iteration", "ret"]]
    # one best configuration per (env, method): also keep only rows of that configuration's runs
    curves = curves.assign(env=curves.env.map(TASKS), method=curves.method.map(METHODS))
    curves.to_csv(HERE / "curves.csv.gz", index=False, compression={"method": "gzip", "mtime": 0},
                  float_format="%.4g")
    print(f"curves: {len(curves)} rows")
    validation(runs)
    configurations(summary)
    settings(summary)
    finals(runs, "Walker2d")


VALIDATED = {"InvertedPendulum", "InvertedDoublePendulum", "HalfCheetah", "Hopper"}
AUTHORS_POPULATION = {"InvertedDoublePendulum": 100}  # conf/variant_task/authors_inverted_double_pendulum.yaml


def validation(runs: pd.DataFrame) -> None:
    r = runs[(runs.source == "main") & runs.env.isin(VALIDATED) & (runs.iteration <= 300)]
    es = r.method == "ES"
    ae = ((r.method == "NSR-AE") & (r.ae_hidden.astype(str) == "100") & (r.sparsity == 0.25) & (r.n_epochs == 5)
          & (r.w_delta == 0.05))
    population = r.n_samples == r.env.map(AUTHORS_POPULATION).fillna(50)  # the variant=authors preset's n
    out = r[(es | ae) & population][["env", "method", "run_dir", "iteration", "ret"]]
    out = out.assign(env=out.env.map(TASKS), method=out.method.map(METHODS))
    out.to_csv(HERE / "validation.csv.gz", index=False, compression={"method": "gzip", "mtime": 0}, float_format="%.5g")
    print(f"validation: {len(out)} rows, {out.run_dir.nunique()} runs")



def configurations(summary: pd.DataFrame) -> None:
    """Per (task, method): its configurations (effective settings, pooled()) and the final mean of
    the best and of the median one."""
    rows = []
    for (env, method), g in summary.groupby(["env", "method"]):
        rows.append({"env": TASKS[env], "method": METHODS[method], "configurations": len(g),
                     "runs_per_configuration": int(g.n_runs.median()), "best_final_mean": g.final_mean.max(),
                     "median_final_mean": g.final_mean.median()})
    pd.DataFrame(rows).to_csv(HERE / "configurations.csv", index=False, float_format="%.1f")
    print(f"configurations: {len(rows)} rows")


def settings(summary: pd.DataFrame) -> None:
    """Per task, the policy the authors' main runs used (stochastic_effective: what their trainer read)."""
    rows = [{"env": TASKS[env], "stochastic": bool(g.stochastic_effective.astype(bool).all()),
             "runs_checked": int(g.n_runs.sum())}
            for env, g in summary.groupby("env") if g.stochastic_effective.astype(bool).nunique() == 1]
    pd.DataFrame(rows).to_csv(HERE / "settings.csv", index=False)
    print(f"settings: {len(rows)} rows")


RUN_COLUMNS = {"source", "run", "run_dir", "iteration", "ret", "reward_pressure", "ret_source"}


def finals(runs: pd.DataFrame, env: str) -> None:
    """<env>_finals.csv: one row per main run of the task, its logged score at its last iteration
    (max_iter) and the configuration it belongs to (its effective setting: every config column but
    those that only say where it was filed, NOT_SETTINGS), so
    claims can be tested on the authors' own runs with the report's statistics."""
    r = runs[(runs.source == "main") & (runs.env == env)]
    r = r[r.iteration == r.max_iter]
    config = [c for c in r.columns if c not in RUN_COLUMNS | NOT_SETTINGS and c not in ("env", "method")]
    keys = r[config].map(str).agg("|".join, axis=1)
    ids = {k: i for i, k in enumerate(sorted(keys.unique()))}
    out = pd.DataFrame({"env": TASKS[env], "method": r.method.map(METHODS), "configuration": keys.map(ids),
                        "run_dir": r.run_dir, "iteration": r.iteration, "final": r.ret})
    out = out.sort_values(["method", "configuration", "run_dir"])
    out.to_csv(HERE / f"{TASKS[env]}_finals.csv", index=False, float_format="%.6g")
    print(f"{TASKS[env]}_finals: {len(out)} runs, {out.configuration.nunique()} configurations")


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else HERE.parents[2] / "shared" / "reference"))
