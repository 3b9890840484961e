"""The simulator backends a run may step its population with, chosen by `backend=`.

  mujoco  the population as one mujoco.batch.Batch, tasks restated in numpy (vec_mujoco.py)
  gym     one gymnasium env per member, any gymnasium MuJoCo id (vec_gym.py): the reference
  mjx     the population as MJX worlds on a JAX device, episodes as one jitted program
          (vec_mjx.py; the `gpu` extra); same kernels as mujoco
  auto    mujoco where it supports the task, else gym
"""

from __future__ import annotations

BACKENDS = ("auto", "mujoco", "gym", "mjx")


def make_vec_env(task, backend: str, members: int = 1):
    if backend not in BACKENDS:
        raise ValueError(f"backend={backend!r}: allowed are {', '.join(BACKENDS)}")
    from nsbench.envs import vec_mujoco

    if backend == "mjx":
        from nsbench.envs.vec_mjx import MJXVecEnv
        return MJXVecEnv(task, members)

    if backend == "mujoco" or (backend == "auto" and vec_mujoco.supports(task)):
        return vec_mujoco.MuJoCoVecEnv(task, members)
    from nsbench.envs.vec_gym import GymVecEnv

    return GymVecEnv(task, members)
