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
(tests/envs/test_mjx.py bounds both). Needs the `gpu` extra: pip install -e ".[gpu]".
"""

from __future__ import annotations

import os

import numpy as np

from nsbench.envs.evaluator import PopulationEvaluator, hold_last, noise_table
from nsbench.envs.vec_mujoco import MuJoCoVecEnv
from nsbench.records import Rollouts

EXTRA_HINT = "backend=mjx needs the gpu extra (jax, mujoco-mjx): pip install -e \".[gpu]\""


def import_jax():
    """jax, jax.numpy and mujoco.mjx, or one line naming the extra."""
    try:
        import jax
        import jax.numpy as jnp
        from mujoco import mjx
    except ImportError as exc:
        raise ValueError(f"{EXTRA_HINT} ({exc})") from None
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


class MJXEvaluator(PopulationEvaluator):
    """PopulationEvaluator.run as one jitted program per generation (see the module docstring).
    Rows of `params` may come from several runs of one task (a fleet): every per-member input is
    per row, and obs_norm may be per row too ((m, obs_dim) mean and std)."""

    def __init__(self, task, *args, **kwargs):
        kwargs["backend"] = "mjx"
        super().__init__(task, *args, **kwargs)
        self.jax, self.jnp = self.vec.jax, self.vec.jnp
        self._programs = {}

    def run(self, params, reset_seeds, noise_seeds=None, obs_norm=None, track_obs=False, on_step=None,
            generation=None, keep_qpos=False) -> Rollouts:
        if on_step is not None:
            raise ValueError("backend=mjx: on_step (the bench's replay of actions) needs a CPU backend")
        jnp = self.jnp
        params = np.atleast_2d(params)
        m = len(params)
        q0, v0 = self.vec.reset_states(reset_seeds)
        data = self.vec.reset_data(q0, v0)
        starts = self.bc.start(q0, self.kin)
        stochastic = self.policy.stochastic and noise_seeds is not None
        noise = (noise_table(noise_seeds, self.horizon, self.policy.act_dim) if stochastic  # the CPU evaluator's
                 else np.zeros((m, 1, self.policy.act_dim))).astype(np.float32)
        mean, std = (np.zeros(self.vec.obs_dim), np.ones(self.vec.obs_dim)) if obs_norm is None else obs_norm
        keep = bool(keep_qpos or self.sampling == "episode")
        key = (keep, stochastic, obs_norm is not None, bool(track_obs))
        if key not in self._programs:
            self._programs[key] = self.jax.jit(self._program(*key))
        layers = [(jnp.asarray(w), jnp.asarray(b)) for w, b in self.policy.unflatten(params)]
        out = self._programs[key](layers, data, jnp.asarray(noise), jnp.asarray(mean, jnp.float32),
                                  jnp.asarray(std, jnp.float32))
        out = {k: np.asarray(v) for k, v in self.jax.device_get(out).items()}
        return self._rollouts(out, m, q0, starts, keep, keep_qpos)

    def _rollouts(self, out, m, q0, starts, keep, keep_qpos) -> Rollouts:
        steps = out["steps"].astype(np.int64)
        bcs = np.zeros((m, self.length, self.bc_dim))
        traces = np.full((m, self.length, 2), np.nan)
        qlog = None
        if keep:
            qlog = out["qlog"].astype(np.float64)
            qlog[0] = q0
            hold_last(qlog, steps)
        if self.sampling == "episode":
            self._sample_episodes(qlog, steps, starts, bcs, traces)
        else:  # slot j: qpos at step min(sample step j, the member's last step)
            reached = self.samples[None, :] <= steps[:, None]
            q = np.where(reached[:, :, None], out["samples_q"][:, : self.length], out["end_q"][:, None]).astype(np.float64)
            flat = q.reshape(m * self.length, -1)
            start = None if starts is None else np.repeat(starts, self.length, axis=0)
            bcs[:] = self.bc.at(flat, start, self.kin).reshape(m, self.length, -1)
            if self.trace_fn:
                traces[:] = self.trace_fn(flat, **self.trace_args).reshape(m, self.length, 2)
        qpos = np.ascontiguousarray(qlog.transpose(1, 0, 2)) if keep_qpos else None
        f64 = lambda k: out[k].astype(np.float64)  # noqa: E731
        return Rollouts(f64("returns"), bcs.reshape(m, -1), traces, steps, f64("obs_sum"), f64("obs_sumsq"),
                        out["obs_count"].astype(np.int64), qpos)

    def _program(self, keep, stochastic, normalise, track_obs):
        """The episode program for one combination of options (each compiles once per batch size)."""
        jax, jnp, vec = self.jax, self.jnp, self.vec
        horizon, length, stop_at = self.horizon, self.length, self.early_stop_return
        slot_of_step = jnp.asarray(np.where(self.slot_of_step >= 0, self.slot_of_step, length))  # L: no sample
        low, high, act_dim = jnp.asarray(vec.act_low, jnp.float32), jnp.asarray(vec.act_high, jnp.float32), self.policy.act_dim

        def act(layers, x, noise):
            h = x
            for i, (w, b) in enumerate(layers):
                h = jnp.einsum("woi,wi->wo", w, h, precision=jax.lax.Precision.HIGHEST) + b
                h = jnp.tanh(h) if i < len(layers) - 1 else h
            a = h[:, :act_dim]
            if stochastic:
                a = a + jax.nn.softplus(h[:, act_dim:]) * noise
            return jnp.clip(a, low, high)

        def program(layers, data, noise, mean, std):
            obs = vec.observe(data)
            m, nq = data.qpos.shape
            c = dict(t=jnp.int32(1), data=data, obs=obs, alive=jnp.ones(m, bool),
                     returns=jnp.zeros(m, obs.dtype), steps=jnp.zeros(m, jnp.int32),
                     samples_q=jnp.zeros((m, length + 1, nq), obs.dtype), end_q=data.qpos,
                     obs_sum=obs if track_obs else jnp.zeros_like(obs),
                     obs_sumsq=obs**2 if track_obs else jnp.zeros_like(obs),
                     obs_count=jnp.full(m, 1 if track_obs else 0, jnp.int32))
            if keep:
                c["qlog"] = jnp.zeros((horizon + 1, m, nq), obs.dtype).at[0].set(data.qpos)

            def body(c):
                t, alive = c["t"], c["alive"]
                x = jnp.clip((c["obs"] - mean) / std, -5.0, 5.0) if normalise else c["obs"]
                a = act(layers, x, jax.lax.dynamic_index_in_dim(noise, t - 1, 1, False) if stochastic else None)
                data, obs, reward, term = vec.control_step(c["data"], jnp.where(alive[:, None], a, 0.0))
                returns = c["returns"] + jnp.where(alive, reward, 0.0)
                if stop_at is not None:
                    term = term | (returns >= stop_at)
                q, col = data.qpos, alive[:, None]
                slot = slot_of_step[t]
                n = dict(c, t=t + 1, data=data, returns=returns, steps=jnp.where(alive, t, c["steps"]),
                         alive=alive & ~term, obs=jnp.where(col, obs, c["obs"]), end_q=jnp.where(col, q, c["end_q"]),
                         samples_q=c["samples_q"].at[:, slot].set(jnp.where(col, q, c["samples_q"][:, slot])))
                if track_obs:
                    still = (alive & ~term)[:, None]
                    n.update(obs_sum=c["obs_sum"] + jnp.where(still, obs, 0.0),
                             obs_sumsq=c["obs_sumsq"] + jnp.where(still, obs**2, 0.0),
                             obs_count=c["obs_count"] + still[:, 0])
                if keep:
                    n["qlog"] = c["qlog"].at[t].set(jnp.where(col, q, c["qlog"][t - 1]))
                return n

            c = jax.lax.while_loop(lambda c: (c["t"] <= horizon) & c["alive"].any(), body, c)
            names = ["returns", "steps", "samples_q", "end_q", "obs_sum", "obs_sumsq", "obs_count"]
            return {k: c[k] for k in names + (["qlog"] if keep else [])}

        return program
