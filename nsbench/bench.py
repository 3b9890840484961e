"""`make bench`: evaluation speed against the naive loop and the physics floor, novelty cost,
the share of a generation spent outside evaluation, and peak memory. Ratios are measured side
by side in this one run; medians over repeats.

  (a) naive:  one gymnasium env per member (with its usual wrappers), a torch forward per
              member per step, members one after another in one process;
  (b) floor:  the very controls (c) applied, replayed open-loop through mujoco.rollout on all
              cores from the same initial states (no policy, no Python per step);
  (c) nsbench: the evaluator a run uses (fast MuJoCo backend, `workers` processes).
Episodes are 1000 steps for every member (Hopper with terminate_when_unhealthy=False), so
all three do the same number of member-steps on the same trajectories.
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import resource
import statistics
import time

import numpy as np


def _median_time(fn, repeats: int, calls: int = 1) -> float:
    """Median over `repeats` of the mean time of `calls` back-to-back calls (calls > 1 for
    sub-millisecond operations, whose single timings are mostly scheduler noise)."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        times.append((time.perf_counter() - t0) / calls)
    return statistics.median(times)


def naive_generation(task, params, seeds, hidden=(64, 64)):
    """The usual research loop: gymnasium.make per member, torch.nn.Sequential per step."""
    import gymnasium as gym
    import torch

    env0 = gym.make(task.gym_id, disable_env_checker=True, **task.kwargs)
    obs_dim, act_dim = env0.observation_space.shape[0], env0.action_space.shape[0]
    sizes = [obs_dim, *hidden, act_dim]
    layers = []
    for i in range(len(sizes) - 1):
        layers.append(torch.nn.Linear(sizes[i], sizes[i + 1]))
        if i < len(sizes) - 2:
            layers.append(torch.nn.Tanh())
    net = torch.nn.Sequential(*layers)
    low, high = env0.action_space.low, env0.action_space.high
    total = 0
    for p, s in zip(params, seeds):
        # nsbench's flat layout, per layer [W row-major (out, in), b], is torch's parameters() order
        torch.nn.utils.vector_to_parameters(torch.as_tensor(np.asarray(p, dtype=np.float32)), net.parameters())
        env = gym.make(task.gym_id, disable_env_checker=True, max_episode_steps=task.max_episode_steps, **task.kwargs)
        obs, _ = env.reset(seed=int(s))
        done = False
        while not done:
            with torch.no_grad():
                a = net(torch.as_tensor(obs, dtype=torch.float32)).numpy()
            obs, _reward, term, trunc, _ = env.step(np.clip(a, low, high))
            total += 1
            done = term or trunc
    return total


def record_controls(evaluator, params, seeds):
    """Run (c) once, capturing the clipped actions each member applied and its initial state."""
    import mujoco

    vec = evaluator.vec
    m, horizon = len(params), evaluator.horizon
    controls = np.zeros((m, horizon, len(vec.act_low)))
    orig = vec.step

    def spy(idx, actions):
        controls[idx, spy.t] = actions
        spy.t += 1
        return orig(idx, actions)

    spy.t = 0
    vec.resize(m)
    vec.step = spy
    try:
        vec.reset(seeds)
        state0 = vec.state(mujoco.mjtState.mjSTATE_FULLPHYSICS)
        evaluator.run(params, seeds)
    finally:
        vec.step = orig
    return state0, controls


def floor_generation(model, frame_skip, state0, controls, threads):
    import mujoco
    from mujoco import rollout

    ctrl = np.repeat(controls, frame_skip, axis=1)
    datas = [mujoco.MjData(model) for _ in range(threads)]
    with rollout.Rollout(nthread=threads) as r:
        r.rollout(model, datas, state0, ctrl)


def bench_evaluation(task_name, gym_id, kwargs, workers, repeats, population=50, horizon=1000):
    from nsbench.envs.evaluator import PopulationEvaluator
    from nsbench.envs.parallel import ParallelEvaluator
    from nsbench.envs.tasks import TaskSpec
    from nsbench.es import ES

    bc = "forward_offset_xz"
    task = TaskSpec(task_name, gym_id, horizon, bc, "root_xz", {}, kwargs)
    local = PopulationEvaluator(task, behavior_length=50, backend="mujoco")
    es = ES(local.policy.init_params(np.random.default_rng(0)), seed=0, population=population)
    params = es.candidates(es.ask(0))
    seeds = np.arange(population) + 1000
    state0, controls = record_controls(local, params, seeds)
    ev = ParallelEvaluator(task, workers, behavior_length=50, backend="mujoco") if workers > 1 else local
    try:
        out = ev.run(params, seeds)
        steps = int(out.steps.sum())
        assert steps == population * horizon, f"{task_name}: episodes ended early ({steps} member-steps)"
        # (b) and (c) alternate, so both see the same machine load; the ratio is the median of
        # the per-pair ratios (these machines are shared and noisy).
        threads = os.cpu_count() or 1
        floor_t, ours_t = [], []
        for _ in range(repeats):
            floor_t.append(_median_time(lambda: floor_generation(local.vec.model, local.vec.frame_skip, state0,
                                                                 controls, threads), 1))
            ours_t.append(_median_time(lambda: ev.run(params, seeds), 1))
    finally:
        if ev is not local:
            ev.close()
    t_floor, t_nsbench = statistics.median(floor_t), statistics.median(ours_t)
    pair_ratio = statistics.median(o / f for o, f in zip(ours_t, floor_t))
    t_naive = _median_time(lambda: naive_generation(task, params, seeds), max(1, repeats // 2))
    row = {"task": task_name, "population": population, "episode_steps": horizon, "workers": workers,
           "floor_threads": threads, "naive_s_per_gen": t_naive, "floor_s_per_gen": t_floor,
           "nsbench_s_per_gen": t_nsbench, "nsbench_over_floor": pair_ratio,
           "naive_over_nsbench": t_naive / t_nsbench}
    return row


def _evotorch(gym_id, kwargs, population, workers, t_nsbench):
    """EvoTorch's GymNE + PGPE on the same task, network and population: in one process, and
    with `workers` Ray actors (its own way to use the cores). Medians of 2 generations after one
    warm-up generation (which starts the actors)."""
    try:
        import evotorch  # noqa: F401
    except ImportError:
        return {"evotorch": "not installed (pip install -e '.[bench]')"}
    import logging

    from evotorch.algorithms import PGPE
    from evotorch.neuroevolution import GymNE

    logging.getLogger("evotorch").setLevel(logging.WARNING)
    row = {}
    for actors in (0, workers) if workers > 1 else (0,):
        if actors:
            import ray

            if not ray.is_initialized():  # quietly: its banner and actor logs would break up the table
                ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False, logging_level=logging.WARNING)
        prob = GymNE(env=gym_id, env_config=dict(kwargs), network="Linear(obs_length, 64) >> Tanh() >> "
                     "Linear(64, 64) >> Tanh() >> Linear(64, act_length)", episode_length=1000, num_actors=actors)
        algo = PGPE(prob, popsize=population, center_learning_rate=0.01, stdev_learning_rate=0.0, stdev_init=0.1)
        algo.step()
        row[f"evotorch_{actors}_actors_s_per_gen"] = _median_time(algo.step, 2)
        if actors:
            prob.kill_actors()
    best = min(row.values())
    return {**row, "evotorch_s_per_gen": best, "speedup_over_evotorch": best / t_nsbench}


def bench_novelty(sizes=(10**3, 10**4, 10**5, 10**6), dim=100, queries=50, repeats=5):
    """Scoring cost per archive/buffer size. All scorers are built first and timed round-robin,
    so drift on a shared machine spreads over every size instead of biasing one."""
    from nsbench.novelty import AENovelty, KNNNovelty

    rng = np.random.default_rng(0)
    q = rng.normal(size=(queries, dim))
    scorers = []
    for n in sizes:
        data = rng.normal(size=(n, dim))
        knn = KNNNovelty(dim, k=10, archive_size=n)
        knn.add(data)
        ae = AENovelty(dim, hidden=(100,), sparsity=0.25, buffer_size=n, seed=0)
        ae.add(data)
        del data
        knn.score(q)  # warm-up: first calls pay allocation, dispatch and cache misses
        for _ in range(50):
            ae.score(q)
        ae.update()
        scorers.append((n, knn, ae))
    times = {n: {"knn": [], "ae": [], "upd": []} for n in sizes}
    for _ in range(repeats):
        for n, knn, ae in scorers:
            times[n]["knn"].append(_median_time(functools.partial(knn.score, q), 1))
            times[n]["ae"].append(_median_time(functools.partial(ae.score, q), 1, calls=50))
            times[n]["upd"].append(_median_time(ae.update, 1, calls=5))
    return [{"archive_size": n, "knn_score_ms": 1e3 * statistics.median(t["knn"]),
             "ae_score_ms": 1e3 * statistics.median(t["ae"]), "ae_update_ms": 1e3 * statistics.median(t["upd"])}
            for n, t in times.items()]


def _tree_rss_mib(root: int | None = None) -> float:
    """Resident memory of a process and all its descendants (the run and its workers), Linux /proc."""
    root = os.getpid() if root is None else root
    parent, rss = {}, {}
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open(f"/proc/{pid}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            parent[int(pid)], rss[int(pid)] = int(fields[1]), int(fields[21])
        except (OSError, IndexError, ValueError):
            continue  # gone, or unreadable
    tree, frontier = {root}, [root]
    while frontier:
        kids = [p for p, pp in parent.items() if pp in frontier and p not in tree]
        tree.update(kids)
        frontier = kids
    return sum(rss.get(p, 0) for p in tree) * os.sysconf("SC_PAGE_SIZE") / 2**20


class _Stopwatch:
    """Callback, last in the list: wall time between generation ends (so the run's own
    logging, checkpoints and recording are inside) and the resident memory of the run."""

    def __init__(self):
        self.stamps, self.rss_mib, self.probe_s = [time.perf_counter()], [], []

    def on_generation(self, record) -> None:
        now = time.perf_counter()
        self.stamps.append(now)
        self.rss_mib.append(_tree_rss_mib())
        self.probe_s.append(time.perf_counter() - now)  # the probe's own time, left out of the next generation

    def generation_seconds(self) -> np.ndarray:
        return np.diff(self.stamps) - np.r_[0.0, self.probe_s[:-1]]


def bench_generation(generations=40, workers=2, profile=None):
    """Whole generations of a real paper-setting HalfCheetah NSR-AE run (metrics, checkpoints
    and the Rerun recording as `python -m nsbench` writes them): the share outside evaluation.
    profile: a path for pyinstrument's text report of a separate, 10-generation run."""
    import tempfile

    import pandas as pd
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from nsbench import results
    from nsbench.cli import CONF_DIR, run

    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = OmegaConf.to_container(compose(config_name="config", overrides=[
            "env=half_cheetah", "method=nsr_ae", "budget=paper", "quiet=true", "plot=false", f"workers={workers}",
            f"generations={generations}"]), resolve=True)
    watch = _Stopwatch()
    with tempfile.TemporaryDirectory() as tmp:
        run(cfg, tmp, extra_callbacks=[watch])
        history = pd.read_csv(os.path.join(tmp, results.METRICS_FILE))
    if profile:  # a second, shorter run: the sampler would take CPU from the timed one's workers
        from pyinstrument import Profiler  # the bench extra: pip install -e '.[bench]'

        profiler = Profiler()
        with tempfile.TemporaryDirectory() as tmp, profiler:
            run({**cfg, "generations": 10}, tmp)
        with open(profile, "w") as f:
            f.write(profiler.output_text(unicode=False, color=False, processor_options={"filter_threshold": 5e-4}))
    whole = watch.generation_seconds()[1:]  # generation 0 pays the workers' first episode set-up
    ev = history["eval_seconds"].to_numpy()[1:]
    gen, ev_med = statistics.median(whole), statistics.median(ev)
    rss = {f"rss_mib_gen{g}": watch.rss_mib[g - 1] for g in sorted({1, generations // 4, generations // 2, generations})}
    return {"generation_s": gen, "evaluation_s": ev_med,
            "non_evaluation_share": statistics.median((w - e) / w for w, e in zip(whole, ev)), **rss}


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m nsbench.bench", description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=7, help="floor/nsbench pairs per task (the naive loop: half)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--tasks", default="half_cheetah,hopper")
    ap.add_argument("--parts", default="generation,evaluation,novelty",
                    help="comma-separated subset of: generation, evaluation, novelty")
    ap.add_argument("--novelty-sizes", default="1000,10000,100000,1000000")
    ap.add_argument("--profile", metavar="PATH", help="write a pyinstrument profile of the whole-generation run")
    args = ap.parse_args(argv)
    tasks = {"half_cheetah": ("HalfCheetah-v5", {}), "hopper": ("Hopper-v5", {"terminate_when_unhealthy": False})}
    parts = set(args.parts.split(","))
    if "generation" in parts:  # first, so the run's memory is not the other parts' leftovers
        _print_generation(bench_generation(workers=args.workers, profile=args.profile))
    if "evaluation" in parts:
        print(f"\n# evaluation: n=50, 1000-step episodes, {os.cpu_count()} cores, workers={args.workers}, "
              f"median of {args.repeats}")
        print(f"{'task':<14}{'naive (a)':>11}{'floor (b)':>11}{'nsbench (c)':>13}{'(c)/(b)':>9}{'(a)/(c)':>9}")
        rows = []
        for name in args.tasks.split(","):
            row = bench_evaluation(name, *tasks[name], workers=args.workers, repeats=args.repeats)
            print(f"{name:<14}{row['naive_s_per_gen']:>10.2f}s{row['floor_s_per_gen']:>10.2f}s"
                  f"{row['nsbench_s_per_gen']:>12.2f}s{row['nsbench_over_floor']:>9.2f}{row['naive_over_nsbench']:>9.2f}")
            rows.append(row)
        # the peer last: its Ray processes would otherwise share the cores with the timings above
        for name, row in zip(args.tasks.split(","), rows):
            row.update(_evotorch(*tasks[name], 50, args.workers, row["nsbench_s_per_gen"]))
            if "speedup_over_evotorch" in row:
                runs = ", ".join(f"{k.split('_')[1]} Ray actors {v:.2f}s" for k, v in row.items()
                                 if k.startswith("evotorch_") and k.endswith("_actors_s_per_gen"))
                print(f"{name:<14}EvoTorch GymNE+PGPE ({runs}): nsbench {row['speedup_over_evotorch']:.2f}x "
                      "faster than its best")
        _stop_ray()
        for row in rows:
            print(json.dumps(row))
    if "novelty" in parts:
        sizes = tuple(int(s) for s in args.novelty_sizes.split(","))
        print("\n# novelty cost: BC dim 100, 50 queries (ms, median)")
        print(f"{'archive/buffer':>15}{'kNN score':>12}{'AE score':>11}{'AE update':>11}")
        for r in bench_novelty(sizes):
            print(f"{r['archive_size']:>15,}{r['knn_score_ms']:>12.2f}{r['ae_score_ms']:>11.2f}{r['ae_update_ms']:>11.2f}")
            print(json.dumps(r))
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"\n# peak RSS of the bench process: {rss:.0f} MiB")


def _stop_ray():
    try:
        import ray
    except ImportError:
        return
    if ray.is_initialized():
        ray.shutdown()


def _print_generation(g):
    print(f"# whole generation (with its logging), HalfCheetah NSR-AE at the paper's settings: "
          f"{g['generation_s']:.2f}s, evaluation {g['evaluation_s']:.2f}s, everything else "
          f"{100 * g['non_evaluation_share']:.1f}% (medians)")
    print("# resident memory of the run (process + workers) after generation "
          + ", ".join(f"{k.removeprefix('rss_mib_gen')}: {v:.0f} MiB" for k, v in g.items() if k.startswith("rss_")))
    print(json.dumps(g))


if __name__ == "__main__":
    main()
