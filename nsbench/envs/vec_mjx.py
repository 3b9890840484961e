"""The MJX backend (`backend=mjx`): a generation's episodes as one jitted JAX program, for GPUs.

`mjx.put_model` of the task's gymnasium model, `jax.vmap` over worlds, a `lax.while_loop` over
control steps (it stops once every world has ended) with the frame skip inside, each world's own
MLP policy, and observations, rewards and terminations from the same kernels as the mujoco
backend (vec_mujoco.py, written once over an array module). A world that has ended keeps stepping
(vmap cannot skip it) but is masked: it adds no reward, steps or observations. Reset states come
from the host with the same per-member seeds and reset noise as the other backends; the qpos at
the L sample steps is kept on device and the BC functions (behaviors.py) read it on the host
once per generation, so every BC and trace is shared with the CPU backends.

MJX computes in float32 (JAX's default, and what GPUs run fast): trajectories follow the float64
C physics closely for a while and then drift, fastest where contacts are made and broken
(tests/envs/test_vec_mjx.py bounds both). Needs the `gpu` extra: pip install -e ".[gpu]".
This module is the vec env (what backends.make_vec_env builds); eval_mjx.py is the evaluator.
"""

from __future__ import annotations

import os

import numpy as np

from nsbench.envs.vec_mujoco import MuJoCoVecEnv

EXTRA_HINT = "backend=mjx needs the gpu extra (jax, mujoco-mjx): pip install -e \".[gpu]\""


def import_jax():
    """jax, jax.numpy and mujoco.mjx, or one line naming the extra."""
    try:
        import jax
        import jax.numpy as jnp
        from mujoco import mjx
    except ImportError as exc:
        raise ValueError(f"{EXTRA_HINT} ({exc})") from None
    # float32 matmuls in full precision on every device (no TF32 on an H100): the parity tolerances,
    # measured against the float64 C physics on JAX's CPU backend, then hold on a GPU too
    jax.config.update("jax_default_matmul_precision", "highest")
    if not jax.config.jax_compilation_cache_dir:  # compiled episode programs survive the process
        jax.config.update("jax_compilation_cache_dir",
                          os.environ.get("NSBENCH_JAX_CACHE", os.path.expanduser("~/.cache/nsbench/jax")))
    return jax, jnp, mjx


def device_info() -> dict:
    """The JAX device the episodes run on (the bench names it beside its figures)."""
    jax, _, _ = import_jax()
    dev = jax.devices()[0]
    return {"jax_backend": jax.default_backend(), "device": getattr(dev, "device_kind", str(dev)),
            "jax": jax.__version__}


def peak_device_mib() -> float | None:
    """Peak device memory in use so far (None on JAX's CPU backend, which does not count it)."""
    jax, _, _ = import_jax()
    peak = (jax.devices()[0].memory_stats() or {}).get("peak_bytes_in_use")
    return None if peak is None else peak / 2**20


class MJXVecEnv:
    """The population as a batch of MJX worlds, with the vector-env interface of MuJoCoVecEnv
    (reset, step, qpos): a control step per call. The evaluator does not step it from Python;
    it runs whole episodes on device (MJXEvaluator). This per-step form is what the parity tests
    compare with the C physics."""

    def __init__(self, task, members: int = 1):
        self.jax, self.jnp, mjx = import_jax()
        self.host = MuJoCoVecEnv(task, 1)  # the model, its reset states and the task's kernel
        self.model, self.frame_skip, self.dt = self.host.model, self.host.frame_skip, self.host.dt
        self.obs_dim, self.act_low, self.act_high = self.host.obs_dim, self.host.act_low, self.host.act_high
        self.kernel = self.host.kernel
        try:
            self.mjx_model = mjx.put_model(self.model)
        except Exception as exc:  # a feature MJX does not implement
            raise ValueError(f"env.gym_id={task.gym_id!r}: MJX cannot run this model ({exc}); "
                             "use backend=mujoco") from None
        self._mjx = mjx
        self.members = members
        self._reset_fn = self.jax.jit(self.jax.vmap(self._reset_world))
        self._step_fn = self.jax.jit(self.control_step)
        self._observe_fn = self.jax.jit(self.observe)
        self.data = None

    def resize(self, members: int) -> None:
        self.members = members

    # --- pure functions over a batch of worlds (traced into the episode program) ---------
    def _reset_world(self, qpos, qvel):
        d = self._mjx.make_data(self.mjx_model).replace(qpos=qpos, qvel=qvel)
        return self._mjx.forward(self.mjx_model, d)

    def _extras(self, data):
        jnp = self.jnp
        if not self.kernel.extras:
            return jnp.zeros((data.qpos.shape[0], 4), data.qpos.dtype)
        return jnp.concatenate([data.site_xpos[:, 0], data.qfrc_constraint[:, :1]], axis=1)

    def observe(self, data):
        return self.kernel.observe(data.qpos, data.qvel, self._extras(data), xp=self.jnp)

    def control_step(self, data, actions):
        """ctrl in, frame_skip physics steps per world, then obs, reward, termination per world."""
        jax, model, mjx = self.jax, self.mjx_model, self._mjx
        x_before = data.qpos[:, 0]

        def world(d, ctrl):
            d = d.replace(ctrl=ctrl)
            return jax.lax.fori_loop(0, self.frame_skip, lambda _, s: mjx.step(model, s), d)

        data = jax.vmap(world)(data, actions.astype(data.ctrl.dtype))
        ex = self._extras(data)
        obs = self.kernel.observe(data.qpos, data.qvel, ex, xp=self.jnp)
        reward, term = self.kernel.outcome(data.qpos, data.qvel, ex, x_before, actions, self.dt, obs, xp=self.jnp)
        return data, obs, reward, term

    # --- the vector-env interface ----------------------------------------------------------
    def reset_states(self, seeds) -> tuple[np.ndarray, np.ndarray]:
        """The very reset states the mujoco and gym backends start from (MuJoCoVecEnv's)."""
        return self.host.reset_states(seeds)

    def reset_data(self, qpos: np.ndarray, qvel: np.ndarray):
        dtype = self.jnp.float32 if not self.jax.config.jax_enable_x64 else self.jnp.float64
        return self._reset_fn(self.jnp.asarray(qpos, dtype), self.jnp.asarray(qvel, dtype))

    def reset(self, seeds) -> np.ndarray:
        self.members = len(seeds)
        self.data = self.reset_data(*self.reset_states(seeds))
        return np.asarray(self._observe_fn(self.data), dtype=np.float64)

    def step(self, idx, actions):
        """Steps every world (the parity tests step all of them) and returns rows idx."""
        idx = np.asarray(idx)
        full = np.zeros((self.members, len(self.act_low)))
        full[idx] = actions
        self.data, obs, reward, term = self._step_fn(self.data, self.jnp.asarray(full))
        pick = lambda a: np.asarray(a)[idx]  # noqa: E731
        return pick(obs).astype(np.float64), pick(reward).astype(np.float64), pick(term)

    def qpos(self, idx) -> np.ndarray:
        return np.asarray(self.data.qpos, dtype=np.float64)[idx]
