"""`python -m nsbench OVERRIDES --plan`: a sweep's grid points, what is done, and what the rest will
cost (the estimate itself: nsbench/results/costs.py), before anything runs."""

from __future__ import annotations

import os
from pathlib import Path

from nsbench.config.sweep_grid import is_tuning
from nsbench.launch.usage import config_flags
from nsbench.results.costs import Point, Speeds, compose_sweep, duration, rates_before, this_sweep


COLUMNS = ["task", "points", "complete", "running", "left", "env steps at most", "run time", "start-up per run",
           "speed from"]


def plan_table(sweep_dir: Path, points: list[Point], parallel: int, before: dict | None = None):
    """Per task: points complete / running / left, env steps at most of those not complete, and
    the run time they need; and the one-line summary every sweep prints as it starts."""
    from nsbench.run.lock import is_held

    here, st = this_sweep(sweep_dir, points, running=is_held)
    sp = Speeds(here, rates_before(sweep_dir) if before is None else before, points)
    rows = []
    for task in dict.fromkeys(p.task for p in points):
        mine = [p for p in points if p.task == task]
        todo = [p for p in mine if st[p.name] != "complete"]
        secs = [sp.seconds(p) for p in todo]
        rows.append({"task": task, "points": len(mine), "complete": sum(st[p.name] == "complete" for p in mine),
                     "running": sum(st[p.name] == "running" for p in mine),
                     "left": sum(st[p.name] == "left" for p in mine),
                     "env steps at most": sum(p.steps_cap for p in todo),
                     "run time": duration(None if None in secs else sum(secs)),
                     "start-up per run": duration(sp.startup[task]) if task in sp.startup else "not measured",
                     "speed from": sp.source.get(task, "no run of this task measured yet")})
    todo = [p for p in points if st[p.name] != "complete"]
    wall = sum(sp.seconds(p) or 0.0 for p in todo) / max(1, parallel)
    unknown = sorted({p.task for p in todo if sp.seconds(p) is None})
    unstarted = sorted({p.task for p in todo if p.task not in sp.startup and p.task not in unknown})
    total = {c: sum(r[c] for r in rows) for c in ("complete", "running", "left", "env steps at most")}
    summary = (f"sweep: {len(points)} grid points ({total['complete']} complete, "
               f"{total['running']} running, {total['left']} left), at most "
               f"{total['env steps at most']:,} env steps to go, about {duration(wall)} with {parallel} "
               f"job{'s' if parallel != 1 else ''} at a time"
               + (f", plus {', '.join(unknown)} (no run measured yet)" if unknown else "")
               + (f"; start-up not included for {', '.join(unstarted)} (no run's start-up measured yet)" if unstarted else ""))
    return rows, summary  # a tuning study before its first trial: no row


def as_text(rows: list[dict]) -> str:
    """The table as columns of text under their headers, figures right-aligned (without pandas)."""
    cells = [COLUMNS] + [[str(r[c]) for c in COLUMNS] for r in rows]
    widths = [max(len(line[i]) for line in cells) for i in range(len(COLUMNS))]
    words = ("task", "speed from")
    return "\n".join("  ".join(v.ljust(w) if c in words else v.rjust(w) for c, v, w in zip(COLUMNS, line, widths)).rstrip()
                     for line in cells)


def parallel_jobs(config) -> int:
    """How many grid points a launch runs at a time: its launcher's n_jobs (joblib: -1 = every
    core); on SLURM the tasks the partition's nodes hold at once (sinfo), at most the array's
    parallelism; on Ray this machine's cores over each task's CPUs (a cluster's cores are not
    known before connecting: counted as this machine's); else one (basic launcher; a fleet steps a
    group in one process)."""
    launcher = config.hydra.get("launcher") or {}
    if "Slurm" in str(launcher.get("_target_", "")):
        from hydra_plugins.nsbench_slurm_launcher.cluster import tasks_at_a_time

        fit = tasks_at_a_time(int(launcher.get("cpus_per_task") or 1), launcher.get("partition"))
        return min(int(launcher.get("array_parallelism") or 256), fit or 256)
    if "RayLauncher" in str(launcher.get("_target_", "")):  # a task per grid point, each of remote.num_cpus
        ray = launcher.get("ray") or {}
        per_task = float((ray.get("remote") or {}).get("num_cpus") or 1)
        cpus = (ray.get("init") or {}).get("num_cpus") or os.cpu_count() or 1  # a cluster's: unknown here
        return max(1, int(cpus // per_task))
    n = launcher.get("n_jobs") or 1
    return os.cpu_count() or 1 if int(n) < 0 else int(n)


def main(argv) -> int:
    """python -m nsbench OVERRIDES --plan: the sweep's grid points, what is done, the env steps and
    time the rest will take; trains nothing."""
    overrides, config_dir, primary = config_flags([a for a in argv if a not in ("--plan", "-m", "--multirun")])
    if primary:
        raise ValueError(f"{primary}: --plan composes nsbench's config.yaml; it takes --config-dir FOLDER, not {primary}")
    config, points = compose_sweep(overrides, config_dir)
    sweep_dir = Path(config.hydra.sweep.dir)
    parallel = parallel_jobs(config)
    rows, summary = plan_table(sweep_dir, points, parallel)
    print(f"plan for {sweep_dir}:")
    if rows:
        print(as_text(rows))
    print(summary)
    if is_tuning(config):  # its points are the trials Optuna asks for, one after another
        trials = int(config.hydra.sweeper.get("trials") or 0)
        print(f"(a tuning study: {trials} trials declared (hydra.sweeper.trials), {len(points)} of them run so far; "
              "each costs about what one run of this config costs)")
    print("(nothing was run: the same command without --plan launches it)")
    return 0
