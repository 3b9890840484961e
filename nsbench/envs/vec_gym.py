"""The reference backend: one gymnasium env per member, stepped one after another.

Gymnasium defines every task; this backend works for any gymnasium MuJoCo id and is what the
fast backend is checked against.
"""

from __future__ import annotations

import numpy as np


class GymVecEnv:
    def __init__(self, task, members: int = 1):
        self.task = task
        self.envs = [task.make()]
        first = self.envs[0]
        self.model = first.model
        self.dt = float(first.dt)
        self.obs_dim = first.observation_space.shape[0]
        self.act_low = first.action_space.low.astype(np.float64)
        self.act_high = first.action_space.high.astype(np.float64)
        self.resize(members)

    def resize(self, members: int) -> None:
        while len(self.envs) < members:
            self.envs.append(self.task.make())
        self.members = members

    def reset(self, seeds) -> np.ndarray:
        return np.stack([e.reset(seed=int(s))[0] for e, s in zip(self.envs, seeds)]).astype(np.float64)

    def step(self, idx: np.ndarray, actions: np.ndarray):
        """Step members `idx` with `actions` (len(idx), act_dim): obs, rewards, terminated."""
        obs = np.empty((len(idx), self.obs_dim))
        rew = np.empty(len(idx))
        term = np.zeros(len(idx), dtype=bool)
        for j, i in enumerate(idx):
            o, r, t, _, _ = self.envs[i].step(actions[j])
            obs[j], rew[j], term[j] = o, r, t
        return obs, rew, term

    def qpos(self, idx) -> np.ndarray:
        return np.stack([self.envs[i].data.qpos for i in idx])
