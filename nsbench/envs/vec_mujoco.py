"""The fast backend: the population stepped as one `mujoco.batch.Batch`, observations, rewards
and terminations computed for all members at once with numpy.

Each kernel below restates one gymnasium v5 task (obs, reward, termination, reset noise) over
a batch; the model comes from gymnasium itself, and the batch runs mj_step exactly as gymnasium
calls it, so trajectories match gymnasium's to floating-point tolerance (tests/envs/test_vec_mujoco_parity.py).
What is skipped: gymnasium's per-step Python wrappers, info dicts, a Python call per member,
and mj_rnePostConstraint (it only fills cacc/cfrc_*, which none of these tasks reads).
"""

from __future__ import annotations

import mujoco
import numpy as np
from gymnasium.utils import seeding as gym_seeding
from mujoco import batch as mujoco_batch

from nsbench.envs import point_maze


class Kernel:
    """Defaults shared by the kernels; each subclass states one gymnasium v5 task. observe and
    outcome take the array module (numpy here, jax.numpy in the MJX backend, envs/vec_mjx.py),
    so both backends run the same statement of each task."""
    noise_scale: float
    accepted_kwargs: tuple = ()  # gymnasium env kwargs this kernel restates
    qvel_gaussian = False  # reset: qvel noise N(0, scale) instead of U(-scale, scale)
    extras = False         # needs site_xpos / qfrc_constraint (bound as batch outputs)

    def reset_noise(self, rng, init_qpos, init_qvel):
        s = self.noise_scale
        qpos = init_qpos + rng.uniform(low=-s, high=s, size=init_qpos.size)
        if self.qvel_gaussian:
            qvel = init_qvel + s * rng.standard_normal(init_qvel.size)
        else:
            qvel = init_qvel + rng.uniform(low=-s, high=s, size=init_qvel.size)
        return qpos, qvel


class InvertedPendulumV5(Kernel):
    noise_scale = 0.01

    def observe(self, q, v, ex, xp=np):
        return xp.concatenate([q, v], axis=1)

    def outcome(self, q, v, ex, x_before, actions, dt, obs, xp=np):
        term = ~xp.isfinite(obs).all(axis=1) | (xp.abs(obs[:, 1]) > 0.2)
        return xp.where(term, 0.0, 1.0), term


class InvertedDoublePendulumV5(Kernel):
    noise_scale = 0.1
    qvel_gaussian = True
    extras = True  # ex[:, 0:3] = site_xpos[0], ex[:, 3] = qfrc_constraint[0]

    def observe(self, q, v, ex, xp=np):
        return xp.concatenate([q[:, :1], xp.sin(q[:, 1:]), xp.cos(q[:, 1:]), xp.clip(v, -10, 10),
                               xp.clip(ex[:, 3:], -10, 10)], axis=1)  # ex's last column: qfrc_constraint[0]

    def outcome(self, q, v, ex, x_before, actions, dt, obs, xp=np):
        x, y = ex[:, 0], ex[:, 2]
        term = y <= 1
        v1, v2 = v[:, 1], v[:, 2]
        dist_penalty = 0.01 * x**2 + (y - 2) ** 2
        vel_penalty = 1e-3 * v1**2 + 5e-3 * v2**2
        return xp.where(term, 0.0, 10.0) - dist_penalty - vel_penalty, term


class HalfCheetahV5(Kernel):
    noise_scale = 0.1
    qvel_gaussian = True

    def observe(self, q, v, ex, xp=np):
        return xp.concatenate([q[:, 1:], v], axis=1)

    def outcome(self, q, v, ex, x_before, actions, dt, obs, xp=np):
        reward = (q[:, 0] - x_before) / dt - 0.1 * xp.sum(xp.square(actions), axis=1)
        return reward, xp.zeros(q.shape[0], dtype=bool)


class PlanarWalker(Kernel):
    """Hopper and Walker2d (hopper_v5.py, walker2d_v5.py): forward speed, +1 while healthy, a
    control cost; the episode ends when unhealthy. Each task states only `healthy`."""
    noise_scale = 5e-3
    accepted_kwargs = ("terminate_when_unhealthy",)

    def __init__(self, terminate_when_unhealthy: bool = True):
        self.terminate = terminate_when_unhealthy

    def observe(self, q, v, ex, xp=np):
        return xp.concatenate([q[:, 1:], xp.clip(v, -10, 10)], axis=1)

    def healthy(self, q, v, xp=np):
        """Each task's health rule (HopperV5, Walker2dV5): the base class is never a task itself."""
        raise NotImplementedError(f"{type(self).__name__} states no health rule: a PlanarWalker task defines healthy()")

    def outcome(self, q, v, ex, x_before, actions, dt, obs, xp=np):
        healthy = self.healthy(q, v, xp)
        reward = (q[:, 0] - x_before) / dt + healthy - 1e-3 * xp.sum(xp.square(actions), axis=1)  # +1 while healthy (a bool adds as 1.0)
        return reward, (~healthy if self.terminate else xp.zeros(q.shape[0], dtype=bool))


class HopperV5(PlanarWalker):
    def healthy(self, q, v, xp=np):
        z, angle = q[:, 1], q[:, 2]
        state = xp.concatenate([q, v], axis=1)[:, 2:]
        return (xp.all((-100.0 < state) & (state < 100.0), axis=1) & (0.7 < z) & (z < xp.inf)
                & (-0.2 < angle) & (angle < 0.2))


class Walker2dV5(PlanarWalker):
    """The task the paper left out (the authors ran it): healthy z in (0.8, 2.0), angle in
    (-1, 1), no bound on the other state entries."""

    def healthy(self, q, v, xp=np):
        z, angle = q[:, 1], q[:, 2]
        return (0.8 < z) & (z < 2.0) & (-1.0 < angle) & (angle < 1.0)


class PointMazeV0(Kernel):
    """nsbench's own maze (envs/point_maze.py states it; this restates it over a batch)."""
    noise_scale = point_maze.RESET_NOISE

    def observe(self, q, v, ex, xp=np):
        return xp.concatenate([q, v], axis=1)

    def outcome(self, q, v, ex, x_before, actions, dt, obs, xp=np):
        return point_maze.outcome(q, xp)


KERNELS = {"InvertedPendulum-v5": InvertedPendulumV5, "InvertedDoublePendulum-v5": InvertedDoublePendulumV5,
           "HalfCheetah-v5": HalfCheetahV5, "Hopper-v5": HopperV5, "Walker2d-v5": Walker2dV5,
           "NSBenchPointMaze-v0": PointMazeV0}


def supports(task) -> bool:
    """The fast backend restates gymnasium's defaults (and the kwargs a kernel names); other
    env kwargs fall back to gymnasium."""
    return task.gym_id in KERNELS and set(task.kwargs) <= set(KERNELS[task.gym_id].accepted_kwargs)


class MuJoCoVecEnv:
    """The population as one `mujoco.batch.Batch`: each member is a state row (qpos, qvel,
    warmstart, ...), stepped in C on one thread (the parallelism is the worker processes'),
    bit-identical to one MjData per member. Python touches the batch only through live
    (members, ...) views, once per control step."""

    def __init__(self, task, members: int = 1):
        if not supports(task):
            raise ValueError(f"env.gym_id={task.gym_id!r} (kwargs {task.kwargs}): the mujoco backend supports "
                             f"{', '.join(KERNELS)} with default kwargs (Hopper, Walker2d: terminate_when_unhealthy); use backend=gym")
        ref = task.make()  # gymnasium builds the model: same XML, same compile flags
        self.model = ref.model
        self.frame_skip = int(ref.frame_skip)
        self.dt = float(ref.dt)
        self.init_qpos = ref.init_qpos.copy()
        self.init_qvel = ref.init_qvel.copy()
        self.obs_dim = ref.observation_space.shape[0]
        self.act_low = ref.action_space.low.astype(np.float64)
        self.act_high = ref.action_space.high.astype(np.float64)
        self.kernel = KERNELS[task.gym_id](**task.kwargs)
        self.members = 0
        self.resize(members)

    def resize(self, members: int) -> None:
        """One state row per member; a new size is a new batch (runs keep one size)."""
        if members == self.members:
            return
        self.batch = mujoco_batch.Batch(self.model, nsim=members,
                                        nthread=1)
        self.members = members
        self._qpos, self._qvel, self._ctrl = (self.batch.bind(f) for f in ("qpos", "qvel", "ctrl"))
        if self.kernel.extras:
            self._site_xpos, self._qfrc_constraint = self.batch.bind("site_xpos"), self.batch.bind("qfrc_constraint")
        self.ex = np.zeros((members, 4))

    def _extras(self, rows):
        if self.kernel.extras:
            self.ex[rows, :3] = self._site_xpos[rows, 0]
            self.ex[rows, 3] = self._qfrc_constraint[rows, 0]
        return self.ex[rows]

    def reset(self, seeds) -> np.ndarray:
        """As MujocoEnv.reset(seed): mj_resetData, reset noise from gymnasium's seeded RNG, mj_forward."""
        n = len(seeds)
        if n > self.members:
            self.resize(n)
        # None is every row, the batch's fast path; rows past n are not read until their own reset,
        # so None or every row's index, and any reset stage, give the same rows
        ids = None if n == self.members else np.arange(n)
        self.batch.reset(ids, stage=mujoco.mjtStage.mjSTAGE_NONE)
        self._qpos[:n], self._qvel[:n] = self.reset_states(seeds)
        self.batch.forward(ids)
        return self.kernel.observe(self._qpos[:n], self._qvel[:n], self._extras(slice(n)))

    def reset_states(self, seeds) -> tuple[np.ndarray, np.ndarray]:
        """(qpos, qvel) rows after the task's reset noise, from gymnasium's seeded RNG per member."""
        rows = [self.kernel.reset_noise(gym_seeding.np_random(int(s))[0], self.init_qpos, self.init_qvel)
                for s in seeds]
        return np.array([q for q, _ in rows]), np.array([v for _, v in rows])

    def step(self, idx: np.ndarray, actions: np.ndarray):
        """One control step for members idx (sorted): ctrl in, frame_skip substeps in C, then
        observations, rewards and terminations for all of them at once."""
        # every row by None or by index: the same rows, the first without a copy (views while nobody has finished)
        everyone = len(idx) == self.members
        rows = slice(None) if everyone else idx
        x_before = self._qpos[rows, 0].copy()
        self._ctrl[rows] = actions
        self.batch.step(None if everyone else idx, nstep=self.frame_skip)
        q, v, ex = self._qpos[rows], self._qvel[rows], self._extras(rows)
        obs = self.kernel.observe(q, v, ex)
        reward, term = self.kernel.outcome(q, v, ex, x_before, actions, self.dt, obs)
        return obs, reward, term

    def qpos(self, idx) -> np.ndarray:
        """A copy: the batch's rows change at the next step."""
        return self._qpos[idx].copy()

    def state(self, spec=mujoco.mjtState.mjSTATE_FULLPHYSICS) -> np.ndarray:
        """(members, size) mj_getState(spec) rows, e.g. to replay the members elsewhere."""
        data = mujoco.MjData(self.model)
        out = np.zeros((self.members, mujoco.mj_stateSize(self.model, spec)))
        for i in range(self.members):
            mujoco.mj_setState(self.model, data, self.batch.state[i], mujoco.mjtState.mjSTATE_INTEGRATION)
            mujoco.mj_getState(self.model, data, out[i], spec)
        return out
