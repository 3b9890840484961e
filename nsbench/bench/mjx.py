"""backend=mjx at fleet sizes: member control-steps per second and seconds per generation of
k runs' episodes in one program (k x 51 worlds), compile time apart, peak device memory; the
share of a real fleet generation outside the physics; and the wall time that puts on the
paper-budget sweeps of Fig 5 and Figs 1-2. On JAX's CPU backend the same table at sizes a
2-core machine can run (the numbers then say nothing about a GPU)."""

from __future__ import annotations

import copy
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from nsbench.bench.timing import tree_rss_mib

POPULATION = 50
# the paper-budget sweeps a fleet would run: (task, runs per fleet, fleets, generations)
FIG5 = [("hopper", 20, 3, 3000), ("hopper", 60, 1, 3000)]  # seq_length: one fleet per L; archive_size: one
# the methods sweep at budget=paper: the four tasks of the paper and budget.extra_envs (Walker2d)
FIGS12 = [("inverted_pendulum", 25, 1, 1000), ("inverted_double_pendulum", 25, 1, 2000),
          ("half_cheetah", 25, 1, 2000), ("hopper", 25, 1, 3000), ("walker2d", 25, 1, 2000)]
# tasks the bench does not time, costed as Hopper: an upper bound for the pendulums (fewer bodies);
# for Walker2d (one more leg than Hopper) an estimate, said so where it is printed
COSTLIEST = {"inverted_pendulum": "hopper", "inverted_double_pendulum": "hopper", "walker2d": "hopper"}
GPU_FLEETS = (1, 20, 60)  # runs per fleet: one run, and the fleets Fig 5's sweeps form (1,020 and 3,060 worlds)


def bench_worlds(task_name: str, gym_id: str, kwargs: dict, fleets, horizon: int, repeats: int,
                 worlds: bool = False) -> list[dict]:
    """One generation's episodes of k runs (k x 51 worlds; worlds=True: k worlds), every episode
    `horizon` steps long."""
    from nsbench.envs.eval_mjx import MJXEvaluator
    from nsbench.envs.tasks import TaskSpec
    from nsbench.envs.vec_mjx import peak_device_mib

    bc = "forward_offset_xz"
    task = TaskSpec(task_name, gym_id, horizon, bc, "root_xz", {}, kwargs)
    ev = MJXEvaluator(task, behavior_length=min(50, horizon), horizon=horizon)
    rows = []
    per_world = worlds
    for k in fleets:
        worlds = k if per_world else k * (POPULATION + 1)
        rng = np.random.default_rng(k)
        params = np.stack([ev.policy.init_params(rng) for _ in range(worlds)])
        seeds = np.arange(worlds)
        t0 = time.perf_counter()
        out = ev.run(params, seeds)
        first = time.perf_counter() - t0
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            out = ev.run(params, seeds)
            times.append(time.perf_counter() - t0)
        s = statistics.median(times)
        steps = int(out.steps.sum())
        rows.append({"task": task_name, "runs": worlds / (POPULATION + 1), "worlds": worlds, "horizon": horizon,
                     "s_per_gen": s,
                     "member_steps_per_s": steps / s, "compile_s": max(first - s, 0.0),
                     "peak_device_mib": peak_device_mib(), "rss_mib": tree_rss_mib()})
    return rows


def fleet_share(task_name: str, runs: int, horizon: int, generations: int = 4, fixed_length: bool = False,
                timings: list | None = None) -> dict:
    """A real fleet: `runs` NSR-AE runs at the paper's settings on backend=mjx, `generations`
    generations; the median share of a fleet generation spent outside its evaluator call (ES,
    novelty, AE updates, metrics, checkpoints), the first generation (compilation) left out.
    fixed_length: Hopper without its termination, so every episode is `horizon` steps (what the
    share is applied to: 1000-step physics, not Hopper's short early episodes). timings: the list
    that gets each generation's (runs, seconds, evaluator seconds) as it ends."""
    from nsbench.config.store import compose_config
    from nsbench.run.fleet import FleetJob, run_fleet

    timings = [] if timings is None else timings  # a list of one's own sees each generation as it ends
    base = compose_config([f"env={task_name}", "method=nsr_ae", "budget=paper", "backend=mjx", "rerun=off",
                           "quiet=true", "plot=false", f"generations={generations}", f"env.max_episode_steps={horizon}",
                           f"behavior.length={min(50, horizon)}",
                           *(["+env.kwargs.terminate_when_unhealthy=false"] if fixed_length else [])])
    with tempfile.TemporaryDirectory() as tmp:  # composed once: the runs differ in their seed alone
        jobs = [FleetJob({**copy.deepcopy(base), "seed": s}, Path(tmp) / str(s)) for s in range(runs)]
        run_fleet(jobs, timings=timings)
    later = timings[1:] or timings
    return {"task": task_name, "runs": runs, "horizon": horizon,
            "fleet_generation_s": statistics.median(t for _, t, _ in later),
            "outside_physics_share": statistics.median((t - e) / t for _, t, e in later)}


def fig5_target(hours: float = 2.0) -> float:
    """Member control-steps per second, end to end, that finish make fig5 BUDGET=paper in `hours`:
    every run's 51 episodes of at most 1000 steps, each of its generations (1.836e10 steps: 2.55M/s
    for 2 h)."""
    steps = sum(runs * fleets * generations * (POPULATION + 1) * 1000 for _, runs, fleets, generations in FIG5)
    return steps / (hours * 3600)


def project(rows: list[dict], share: float) -> dict:
    """Hours for the paper-budget sweeps, from seconds per generation against worlds (linear
    between the measured fleet sizes and beyond them: conservative where a GPU is not yet full),
    divided by (1 - the share outside the physics)."""
    def seconds(task, runs):
        measured = [r for r in rows if r["task"] == COSTLIEST.get(task, task)]
        if not measured:
            return None
        w = np.array([r["worlds"] for r in measured], float)
        s = np.array([r["s_per_gen"] * 1000 / r["horizon"] for r in measured])  # to 1000-step episodes
        worlds = runs * (POPULATION + 1)
        if len(w) == 1:  # one size measured: proportional to the worlds
            return float(s[0] * worlds / w[0]) / (1 - share)
        if worlds > w.max():  # extend the last segment
            slope = (s[-1] - s[-2]) / (w[-1] - w[-2])
            return float(s[-1] + slope * (worlds - w[-1])) / (1 - share)
        return float(np.interp(worlds, w, s)) / (1 - share)

    out = {}
    for name, plan in (("fig5_paper_h", FIG5), ("figs1_2_paper_h", FIGS12)):
        parts = [seconds(task, runs) for task, runs, _, _ in plan]
        out[name] = None if None in parts else sum(p * n * g for p, (_, _, n, g) in zip(parts, plan)) / 3600
    return out
