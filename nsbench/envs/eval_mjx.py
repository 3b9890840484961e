"""backend=mjx's evaluator: PopulationEvaluator.run as one jitted JAX program per generation over
the MJX vec env (vec_mjx.py). Apart from vec_mjx so that the backends (backends.py, which builds
vec envs) and the evaluators (evaluator.py, which uses them) import in one direction only.
"""

from __future__ import annotations

import numpy as np

from nsbench.core.records import Rollouts
from nsbench.envs.evaluator import PopulationEvaluator, hold_last, noise_table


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
