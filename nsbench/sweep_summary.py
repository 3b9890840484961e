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

import pandas as pd
from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf

from nsbench import results
from nsbench.lock import is_held
from nsbench.sweep_grid import (LAUNCHES_FILE, PAPER_SWEEPS, dirname, grid_points, is_tuning,  # noqa: F401 (re-exported)
                                point_names, typed_overrides)

log = logging.getLogger("nsbench")


def expected_points(sweep: str, budget: str, overrides=()) -> list[str]:
    """The run folder names of a sweep's whole grid at a budget, composed from its config as
    `python -m nsbench +sweep=SWEEP budget=BUDGET OVERRIDES` would launch it (whatever subset
    an earlier launch ran)."""
    from hydra import compose, initialize_config_dir

    from nsbench.config.store import CONF_DIR

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        config = compose(config_name="config", overrides=[f"+sweep={sweep}", f"budget={budget}", *overrides],
                         return_hydra_config=True)
    return point_names(config)


def budget_sweeps(budget: str) -> list[str]:
    """The paper's sweeps a budget defines (budget.sweeps: budget=long runs the methods sweep only),
    so a report at that budget neither launches nor waits for the others."""
    from hydra import compose, initialize_config_dir

    from hydra.errors import MissingConfigException

    from nsbench.config.checks import ConfigError
    from nsbench.config.store import CONF_DIR

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        try:
            config = compose(config_name="config", overrides=[f"budget={budget}"])
        except MissingConfigException:
            names = sorted(p.stem for p in (CONF_DIR / "budget").glob("*.yaml"))
            raise ConfigError(f"budget={budget}: allowed are {', '.join(names)}") from None
    return sweeps_in(config)


def sweeps_in(config: DictConfig) -> list[str]:
    """budget.sweeps of a composed config (schema.Budget's default where its budget has none)."""
    from nsbench.config.checks import Subset

    value = OmegaConf.select(config, "budget.sweeps", default=",".join(PAPER_SWEEPS))
    Subset(PAPER_SWEEPS)("budget.sweeps", value)
    return [s.strip() for s in value.split(",")]


def summarize(config: DictConfig) -> pd.DataFrame:
    sweep_dir = Path(config.hydra.sweep.dir)
    rows = []
    for name in point_names(config):
        run_dir = sweep_dir / name
        try:
            info = results.read_run_json(run_dir)
        except ValueError as exc:
            info = {"status": "failed", "error": str(exc)}
        status = "missing" if info is None else info["status"]
        if status == "complete" and results.damage(run_dir):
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
        df.to_csv(out / "summary.csv", index=False)
        try:
            df.to_parquet(out / "summary.parquet", index=False)
        except ImportError:  # pyarrow is a core dependency; keep the CSV if it is missing
            pass
        counts = ", ".join(f"{n} {s}" for s, n in df["status"].value_counts().items())
        what = "trial runs" if is_tuning(config) else "grid points"
        log.info(f"sweep summary: {len(df)} {what} ({counts}): {out / 'summary.csv'}")


PROGRESS_FILE = ".progress.json"
LOCAL_WORKER_LAUNCHERS = ("JoblibLauncher", "LocalLauncher")  # a worker process per job on this machine (local, submitit_local)
FINISHED = ("complete", "failed")


def count_with_status(sweep_dir: Path, names, statuses=FINISHED) -> int:
    """How many of the named run folders have a run.json whose status is one of `statuses`."""
    done = 0
    for name in names:
        try:
            info = results.read_run_json(Path(sweep_dir) / name)
        except ValueError:
            info = None
        done += bool(info and info.get("status") in statuses)
    return done


class SweepProgress(Callback):
    """One line per finished grid point: done/total and an ETA from this launch's pace. The
    sweep's grid is written when it starts (<sweep dir>/.progress.json); each job, in whatever
    process a launcher runs it, counts the finished run folders on disk."""

    def on_multirun_start(self, config: DictConfig, **kwargs) -> None:
        from nsbench import plan
        from nsbench.relaunch import hydra_config
        from nsbench.sweep_grid import is_tuning

        if any(name in str(config.hydra.launcher.get("_target_", "")) for name in LOCAL_WORKER_LAUNCHERS):
            from nsbench.stopping import forward_to_workers

            forward_to_workers()  # kill <pid> of this process stops its workers cleanly
        if is_tuning(config):  # no grid to count down: the sweeper logs its trials
            return
        sweep_dir = Path(config.hydra.sweep.dir)
        names = point_names(config)
        sweep_dir.mkdir(parents=True, exist_ok=True)
        state = {"names": names, "started": time.time(), "done_at_start": count_with_status(sweep_dir, names)}
        try:  # the plan's one line, and what the ETA needs: each point's cost, the speeds known before
            with hydra_config(config):  # launcher=slurm's keys read Hydra's config, set only per job
                points = plan.point_costs(config, plan.compose_in_app)
            before, parallel = plan.rates_before(sweep_dir), plan.parallel_jobs(config)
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
            from nsbench import plan

            points = [plan.Point(**p) for p in state["points"]]
            here, st = plan.this_sweep(sweep_dir, points)
            seconds = plan.eta_seconds(points, plan.Speeds(here, state["before"], points), st, state["parallel"])
            if seconds is not None:
                eta = f", ETA {plan.duration(seconds)} (the points left, weighed by their steps)"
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
