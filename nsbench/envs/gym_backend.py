"""Population evaluation through gymnasium: one env per member, one batched policy forward
for the whole population per control step.

This is the reference backend and works for any gymnasium id; gymnasium defines each task.
"""

from __future__ import annotations

import numpy as np

from nsbench import seeding
from nsbench.envs.behaviors import BC_FUNCTIONS, TRACE_FUNCTIONS, sample_steps
from nsbench.envs.rollout import Rollouts
from nsbench.envs.tasks import TaskSpec
from nsbench.policy import MLPPolicy


class GymEvaluator:
    def __init__(self, task: TaskSpec, behavior_length: int, horizon: int | None = None,
                 hidden=(64, 64), stochastic: bool = False):
        task.validate()
        self.task = task
        self.horizon = int(horizon or task.max_episode_steps)
        self.envs: list = [task.make()]
        env = self.envs[0]
        self.bc = BC_FUNCTIONS[task.bc]
        self.trace_fn = TRACE_FUNCTIONS.get(task.trace) if task.trace else None
        self.bc_dim = self.bc.dim(env)
        self.length = int(behavior_length)
        self.samples = sample_steps(self.horizon, self.length)
        self.slot_of_step = {int(s): j for j, s in enumerate(self.samples)}
        self.policy = MLPPolicy(
            obs_dim=env.observation_space.shape[0], act_dim=env.action_space.shape[0],
            act_low=env.action_space.low.astype(np.float64), act_high=env.action_space.high.astype(np.float64),
            hidden=tuple(hidden), stochastic=stochastic)

    @property
    def behavior_dim(self) -> int:
        return self.length * self.bc_dim

    def _ensure_envs(self, m: int) -> None:
        while len(self.envs) < m:
            self.envs.append(self.task.make())

    def run(self, params: np.ndarray, reset_seeds, noise_seeds=None, obs_norm=None) -> Rollouts:
        """Roll out one episode per row of `params` (m, P).

        reset_seeds: (m,) int seeds for env.reset; noise_seeds: (m,) seeds for the stochastic
        policy's action noise, or None for the deterministic mean action; obs_norm: (mean, std)
        applied to observations before the policy, or None.
        """
        params = np.atleast_2d(params)
        m = len(params)
        self._ensure_envs(m)
        envs = self.envs[:m]
        layers = self.policy.unflatten(params)
        obs = np.stack([e.reset(seed=int(s))[0] for e, s in zip(envs, reset_seeds)]).astype(np.float64)
        starts = [self.bc.start(e) for e in envs]
        noise_rngs = None
        if self.policy.stochastic and noise_seeds is not None:  # seed < 0: the mean action
            noise_rngs = [np.random.default_rng(int(s)) if s >= 0 else None for s in noise_seeds]
        returns = np.zeros(m)
        steps = np.zeros(m, dtype=np.int64)
        bcs = np.zeros((m, self.length, self.bc_dim))
        traces = np.full((m, self.length, 2), np.nan)
        alive = np.ones(m, dtype=bool)
        obs_sum, obs_sumsq, obs_count = obs.sum(0), (obs**2).sum(0), m
        for t in range(1, self.horizon + 1):
            x = obs if obs_norm is None else np.clip((obs - obs_norm[0]) / obs_norm[1], -5.0, 5.0)
            noise = None
            if noise_rngs is not None:
                noise = np.stack([r.standard_normal(self.policy.act_dim) if r is not None
                                  else np.zeros(self.policy.act_dim) for r in noise_rngs])
            actions = self.policy.act(layers, x, noise)
            slot = self.slot_of_step.get(t)
            for i in np.flatnonzero(alive):
                o, r, terminated, _, _ = envs[i].step(actions[i])
                obs[i] = o
                returns[i] += r
                steps[i] = t
                if slot is not None or terminated:
                    point = self.bc.fn(envs[i], starts[i])
                    trace = self.trace_fn(envs[i]) if self.trace_fn else None
                    last = self.length if terminated else slot + 1
                    first = slot if slot is not None else int(np.searchsorted(self.samples, t))
                    bcs[i, first:last] = point
                    if trace is not None:
                        traces[i, first:last] = trace
                if terminated:
                    alive[i] = False
            live = obs[alive]
            obs_sum += live.sum(0)
            obs_sumsq += (live**2).sum(0)
            obs_count += len(live)
            if not alive.any():
                break
        return Rollouts(returns, bcs.reshape(m, -1), traces, steps, obs_sum, obs_sumsq, obs_count)


def member_seeds(seed: int, generation: int, members: int, stream: int) -> np.ndarray:
    """Seeds for `members` perturbed members and then the centre (last row)."""
    ids = list(range(members)) + [seeding.CENTRE]
    return np.array([seeding.int_seed(seed, generation, i, stream) for i in ids], dtype=np.int64)
