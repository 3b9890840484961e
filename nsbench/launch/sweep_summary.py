"""After a multirun: one table listing every grid point of the sweep and its state.

A Hydra callback (conf/config.yaml, hydra.callbacks) that expands the sweep's grid as Hydra's
basic sweeper does (the cartesian product of the sweep overrides, later values of a key
replacing earlier ones), names each point's run folder as Hydra's override_dirname does (the
point's overrides but the excluded keys, sorted, joined), and writes <sweep dir>/summary.csv
(and .parquet): complete, failed (with the error), interrupted (SIGINT/SIGTERM; resumable),
running (its folder's lock is held by a live process, e.g. another launch), incomplete
(started, not finished, nobody running it) or missing (never started). Only Hydra's public override parser is used.
"""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path

from hydra.experimental.callback import Callback
from omegaconf import DictConfig

from nsbench.config.compose import budget_sweeps
from nsbench.config.sweep_grid import is_tuning, point_names, typed_overrides
from nsbench.results import run_folder
from nsbench.results.run_folder import LAUNCHES_FILE, PROGRESS_FILE, SUMMARY_FILE, count_with_status
from nsbench.run.lock import is_held

log = logging.getLogger("nsbench")


def summarize(config: DictConfig) -> pd.DataFrame:
    # pandas at a sweep's end, not at import: Hydra builds this callback for every single run too
    import pandas as pd

    from nsbench.results import integrity

    sweep_dir = Path(config.hydra.sweep.dir)
    rows = []
    for name in point_names(config):
        run_dir = sweep_dir / name
        try:
            info = run_folder.read_run_json(run_dir)
        except ValueError as exc:
            info = {"status": "failed", "error": str(exc)}
        status = "missing" if info is None else info["status"]
        if status == "complete" and integrity.damage(run_dir):
            status = "damaged"  # its relaunch computes it again (runner.set_aside)
        if status == "running" or (status != "complete" and is_held(run_dir)):
            status = "running" if is_held(run_dir) else "incomplete"  # running now, or left by a dead run
        rows.append({"grid_point": name, "status": status, "run_dir": str(run_dir),
                     "final_performance": (info or {}).get("final_performance"),
                     "error": (info or {}).get("error")})
    return pd.DataFrame(rows, columns=["grid_point", "status", "run_dir", "final_performance", "error"])


class SweepSummary(Callback):
    def on_multirun_end(self, config: DictConfig, **kwargs) -> None:
        df = summarize(config)
        out = Path(config.hydra.sweep.dir)
        out.mkdir(parents=True, exist_ok=True)
        df.to_csv(out / SUMMARY_FILE, index=False)
        try:
            df.to_parquet(out / SUMMARY_FILE.replace(".csv", ".parquet"), index=False)
        except ImportError:  # pyarrow is a core dependency; keep the CSV if it is missing
            pass
        counts = ", ".join(f"{n} {s}" for s, n in df["status"].value_counts().items())
        what = "trial runs" if is_tuning(config) else "grid points"
        log.info(f"sweep summary: {len(df)} {what} ({counts}): {out / SUMMARY_FILE}")


LOCAL_WORKER_LAUNCHERS = ("JoblibLauncher", "LocalLauncher")  # a worker process per job on this machine (local, submitit_local)


class SweepProgress(Callback):
    """One line per finished grid point: done/total and an ETA from this launch's pace. The
    sweep's grid is written when it starts (<sweep dir>/.progress.json); each job, in whatever
    process a launcher runs it, counts the finished run folders on disk."""

    def on_multirun_start(self, config: DictConfig, **kwargs) -> None:
        from nsbench.config.compose import GroupedComposer, hydra_config
        from nsbench.config.sweep_grid import is_tuning
        from nsbench.launch import plan
        from nsbench.results import costs

        if any(name in str(config.hydra.launcher.get("_target_", "")) for name in LOCAL_WORKER_LAUNCHERS):
            from nsbench.run.stopping import forward_to_workers

            forward_to_workers()  # kill <pid> of this process stops its workers cleanly
        if is_tuning(config):  # no grid to count down: the sweeper logs its trials
            return
        sweep_dir = Path(config.hydra.sweep.dir)
        names = point_names(config)
        sweep_dir.mkdir(parents=True, exist_ok=True)
        state = {"names": names, "started": time.time(), "done_at_start": count_with_status(sweep_dir, names)}
        try:  # the plan's one line, and what the ETA needs: each point's cost, the speeds known before
            with hydra_config(config):  # launcher=slurm's keys read Hydra's config, set only per job
                points = costs.point_costs(config, GroupedComposer())
            before, parallel = costs.rates_before(sweep_dir), plan.parallel_jobs(config)
            log.info(plan.plan_table(sweep_dir, points, parallel, before)[1])
            state.update(points=[p.__dict__ for p in points], before=before, parallel=parallel)
        except Exception as exc:  # noqa: BLE001 -- an estimate must never stop a sweep
            log.warning(f"sweep: no cost estimate ({type(exc).__name__}: {exc})")
        (sweep_dir / PROGRESS_FILE).write_text(json.dumps(state))
        launch = {"points": names, "overrides": typed_overrides(config), "started": state["started"]}
        with open(sweep_dir / LAUNCHES_FILE, "a") as f:  # multirun.yaml keeps only the last launch
            f.write(json.dumps(launch) + "\n")

    def on_job_end(self, config: DictConfig, job_return, **kwargs) -> None:
        sweep_dir = Path(config.hydra.sweep.dir)
        try:
            state = json.loads((sweep_dir / PROGRESS_FILE).read_text())
        except (OSError, ValueError):
            return  # a lone run, or a sweep started by an older nsbench
        names, total = state["names"], len(state["names"])
        done = count_with_status(sweep_dir, names)
        eta = ""
        if "points" in state and done < total:
            from nsbench.results import costs

            points = [costs.Point(**p) for p in state["points"]]
            here, st = costs.this_sweep(sweep_dir, points)
            seconds = costs.eta_seconds(points, costs.Speeds(here, state["before"], points), st, state["parallel"])
            if seconds is not None:
                eta = f", ETA {costs.duration(seconds)} (the points left, weighed by their steps)"
        log.info(f"sweep: {done}/{total} grid points done{eta}")


# the make targets of the paper's figures and the sweeps each draws (the Makefile's prerequisites)
FIGURE_SWEEPS = {"fig1": ("methods",), "fig2": ("methods",), "fig-aggregate": ("methods",),
                 "fig3": ("sparsity",), "fig4": ("sparsity",), "fig5": ("seq_length", "archive_size")}


def budget_figures(budget: str) -> list[str]:
    """The figure targets a budget can draw: those whose sweeps it defines all of (budget=long:
    fig1, fig2 and fig-aggregate), so `make figures BUDGET=long` draws them and stops at none."""
    sweeps = set(budget_sweeps(budget))
    return [fig for fig, needs in FIGURE_SWEEPS.items() if sweeps.issuperset(needs)]


if __name__ == "__main__":  # make report / figures: the budget's sweeps (or --figures: figures) as make targets
    import sys

    from nsbench.config.checks import ConfigError

    try:
        if sys.argv[2:] == ["--figures"]:
            print(*budget_figures(sys.argv[1]))
        else:
            print(*(f"sweep-{s}" for s in budget_sweeps(sys.argv[1])))
    except ConfigError as exc:
        sys.exit(f"nsbench: error: {exc}")
