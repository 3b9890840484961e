"""Evaluation speed: (a) the naive loop, (b) the physics floor, (c) nsbench's evaluator, on
the same trajectories (see the package docstring)."""

from __future__ import annotations

import os
import statistics

import numpy as np

from nsbench.bench.timing import median_time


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

    def keep(t, members, actions):
        controls[members, t - 1] = actions

    vec.resize(m)
    vec.reset(seeds)
    state0 = vec.state(mujoco.mjtState.mjSTATE_FULLPHYSICS)
    evaluator.run(params, seeds, on_step=keep)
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
    from nsbench.method.es import ES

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
            floor_t.append(median_time(lambda: floor_generation(local.vec.model, local.vec.frame_skip, state0,
                                                                 controls, threads), 1))
            ours_t.append(median_time(lambda: ev.run(params, seeds), 1))
    finally:
        if ev is not local:
            ev.close()
    t_floor, t_nsbench = statistics.median(floor_t), statistics.median(ours_t)
    pair_ratio = statistics.median(o / f for o, f in zip(ours_t, floor_t))
    t_naive = median_time(lambda: naive_generation(task, params, seeds), max(1, repeats // 2))
    row = {"task": task_name, "population": population, "episode_steps": horizon, "workers": workers,
           "floor_threads": threads, "naive_s_per_gen": t_naive, "floor_s_per_gen": t_floor,
           "nsbench_s_per_gen": t_nsbench, "nsbench_over_floor": pair_ratio,
           "naive_over_nsbench": t_naive / t_nsbench}
    return row
