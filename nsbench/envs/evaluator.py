"""Population evaluation: all members' episodes stepped together, one batched policy forward
per control step, over a vector env (gymnasium's reference envs or the fast MuJoCo backend).

run(params (m, P), reset_seeds (m,)) -> Rollouts. The evaluator knows nothing of ES.
"""

from __future__ import annotations

import numpy as np

from nsbench.core.records import Rollouts
from nsbench.envs.backends import make_vec_env
from nsbench.envs.behaviors import (
    AUTHORS_BC,
    BC_FUNCTIONS,
    TRACE_FUNCTIONS,
    TRACE_LABELS,
    episode_sample_steps,
    sample_steps,
)
from nsbench.envs.policy import MLPPolicy
from nsbench.envs.tasks import TaskSpec


def noise_table(noise_seeds, horizon: int, act_dim: int) -> np.ndarray:
    """(m, horizon, act_dim): each member's action noise from its own seed, one draw per step in
    order (the same numbers as drawing step by step); zeros for a negative seed (the mean action)."""
    table = np.zeros((len(noise_seeds), horizon, act_dim))
    for i, s in enumerate(noise_seeds):
        if s >= 0:
            table[i] = np.random.default_rng(int(s)).standard_normal((horizon, act_dim))
    return table


def hold_last(qlog: np.ndarray, steps) -> None:
    """qlog (horizon + 1, m, nq) in place: after its last step, each member holds its position."""
    for i, t_i in enumerate(steps):
        qlog[t_i + 1:, i] = qlog[t_i, i]


class PopulationEvaluator:
    """characteristic: "paper" (the task's BC) or "authors" (its AUTHORS_BC counterpart);
    sampling: "horizon" (L points over the full horizon, recorded as the episode runs) or
    "episode" (the authors' points over the episode as it ran: every step's qpos is kept and
    sampled at the end); early_stop_return: an episode ends once its return reaches it."""

    def __init__(self, task: TaskSpec, behavior_length: int, horizon: int | None = None,
                 hidden=(64, 64), stochastic: bool = False, backend: str = "auto", characteristic: str = "paper",
                 sampling: str = "horizon", early_stop_return: float | None = None):
        task.validate()
        self.horizon = int(horizon or task.max_episode_steps)
        self.vec = make_vec_env(task, backend)
        self.bc = BC_FUNCTIONS[task.bc if characteristic == "paper" else AUTHORS_BC[task.bc]]
        self.kin = None
        if self.bc.kinematic:
            from nsbench.envs.kinematics import Kinematics
            self.kin = Kinematics(self.vec.model)
        self.sampling, self.early_stop_return = sampling, early_stop_return
        self.task_trace = task.trace
        self.trace_fn = TRACE_FUNCTIONS.get(task.trace) if task.trace else None
        self.trace_args = dict(task.trace_args or {})
        self.bc_dim = self.bc.dim(self.vec.model)
        self.length = int(behavior_length)
        self.samples = sample_steps(self.horizon, self.length)
        self.slot_of_step = np.full(self.horizon + 1, -1)
        self.slot_of_step[self.samples] = np.arange(self.length)
        self.policy = MLPPolicy(obs_dim=self.vec.obs_dim, act_dim=len(self.vec.act_low), act_low=self.vec.act_low,
                                act_high=self.vec.act_high, hidden=tuple(hidden), stochastic=stochastic)

    @property
    def behavior_dim(self) -> int:
        return self.length * self.bc_dim

    def scene(self):
        """The task's geoms and body frames for a 3-D view (envs/scene.py)."""
        from nsbench.envs.scene import Scene

        return Scene(self.vec.model, self.vec.dt)

    @property
    def bc_labels(self) -> list[str]:
        return self.bc.labels(self.vec.model)

    @property
    def trace_labels(self) -> tuple | None:
        return TRACE_LABELS.get(self.task_trace) if self.trace_fn else None

    @property
    def sample_times(self) -> np.ndarray:
        """Seconds into the episode of the L samples of a BC and a trace (sampling=horizon)."""
        return self.samples * self.vec.dt

    def _record(self, bcs, traces, idx, starts, first, last):
        """Write the current positions of members idx into sample slots [first, last[j])."""
        q = self.vec.qpos(idx)
        point = self.bc.at(q, starts[idx] if starts is not None else None, self.kin)
        trace = self.trace_fn(q, **self.trace_args) if self.trace_fn else None
        for j, i in enumerate(idx):
            bcs[i, first:last[j]] = point[j]
            if trace is not None:
                traces[i, first:last[j]] = trace[j]

    def run(self, params: np.ndarray, reset_seeds, noise_seeds=None, obs_norm=None, track_obs=False,
            on_step=None, generation=None, keep_qpos=False) -> Rollouts:
        """One episode per row of `params`. noise_seeds: per-member seeds for the stochastic
        policy's action noise (a negative seed, or None: the mean action); obs_norm: (mean, std);
        track_obs: also return per-member observation sums (for observation normalisation);
        on_step(t, members, actions): told the clipped actions applied at each control step (the
        bench replays them through the bare physics); generation: for messages only; keep_qpos:
        also return every member's joint positions at every step (Rollouts.qpos, for a 3-D replay)."""
        params = np.atleast_2d(params)
        m = len(params)
        if self.vec.members < m:
            self.vec.resize(m)
        layers = self.policy.unflatten(params)
        obs = self.vec.reset(reset_seeds)
        starts = self.bc.start(self.vec.qpos(np.arange(m)), self.kin)
        qlog = None  # every step's qpos: for the authors' sampling, or when asked for
        if keep_qpos or self.sampling == "episode":
            qlog = np.zeros((self.horizon + 1, m, self.vec.model.nq))
            qlog[0] = self.vec.qpos(np.arange(m))
        noise = None  # each member's action noise for the whole horizon, from its own stream
        if self.policy.stochastic and noise_seeds is not None:
            noise = noise_table(noise_seeds, self.horizon, self.policy.act_dim)
        returns = np.zeros(m)
        steps = np.zeros(m, dtype=np.int64)
        bcs = np.zeros((m, self.length, self.bc_dim))
        traces = np.full((m, self.length, 2), np.nan)
        alive = np.arange(m)
        # Per-member sums, added up in member order by the caller: identical for any split of
        # the population over workers.
        obs_sum, obs_sumsq, obs_count = obs.copy(), obs**2, np.ones(m, dtype=np.int64)
        if not track_obs:
            obs_sum[:], obs_sumsq[:], obs_count[:] = 0.0, 0.0, 0
        for t in range(1, self.horizon + 1):
            # The forward pass runs for all m members (finished ones on their last observation):
            # cheaper than gathering the live members' weights every step.
            x = obs if obs_norm is None else np.clip((obs - obs_norm[0]) / obs_norm[1], -5.0, 5.0)
            step_noise = noise[:, t - 1] if noise is not None else None
            everyone = len(alive) == m  # no fancy indexing while nobody has finished
            rows = slice(None) if everyone else alive
            actions = self.policy.act(layers, x, step_noise)
            applied = actions if everyone else actions[alive]
            if on_step is not None:
                on_step(t, alive, applied)
            o, r, term = self.vec.step(alive, applied)
            returns[rows] += r
            steps[rows] = t
            obs[rows] = o
            if self.early_stop_return is not None:
                term = term | (returns[rows] >= self.early_stop_return)
            if qlog is not None:
                qlog[t, rows] = self.vec.qpos(alive)
            if self.sampling != "episode":  # (the authors' sampling picks its points at the end)
                slot = int(self.slot_of_step[t])
                rec = term | (slot >= 0)
                if rec.any():
                    first = slot if slot >= 0 else int(np.searchsorted(self.samples, t))
                    last = np.where(term[rec], self.length, slot + 1)
                    self._record(bcs, traces, alive[rec], starts, first, last)
            if term.any():
                alive = alive[~term]
                if len(alive) == 0:
                    break
                o = o[~term]
            if track_obs:
                obs_sum[alive] += o
                obs_sumsq[alive] += o**2
                obs_count[alive] += 1
        if self.sampling == "episode":
            self._sample_episodes(qlog, steps, starts, bcs, traces)
        qpos = None
        if keep_qpos:  # (m, horizon + 1, nq), a finished member holding its last position
            hold_last(qlog, steps)
            qpos = np.ascontiguousarray(qlog.transpose(1, 0, 2))
        return Rollouts(returns, bcs.reshape(m, -1), traces, steps, obs_sum, obs_sumsq, obs_count, qpos)

    def _sample_episodes(self, qlog, steps, starts, bcs, traces):
        """BCs (and display paths) at the authors' L points of each member's episode; a member
        whose trajectory was empty gets a BC of zeros, as in their code."""
        for i, t_i in enumerate(steps):
            at = episode_sample_steps(int(t_i), self.length)
            q = qlog[at, i]
            start = None if starts is None else np.repeat(starts[i : i + 1], self.length, axis=0)
            bcs[i] = np.where((at > 0)[:, None], self.bc.at(q, start, self.kin), 0.0)
            if self.trace_fn:
                traces[i] = self.trace_fn(q, **self.trace_args)

    def close(self) -> None:
        """Nothing to release in-process (ParallelEvaluator stops its workers here)."""
