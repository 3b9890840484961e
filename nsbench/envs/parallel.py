"""Persistent worker processes, each owning a contiguous slice of the population.

Every member's episode depends only on its own parameters and seeds, so the merged result is
identical for any number of workers. Workers are started once per run (forkserver), keep their
MuJoCo batch between generations, and exchange only parameters in and plain arrays out.

Processes rather than the MuJoCo batch's own threads: with threads, the policy forward and the
numpy kernels run serially between the parallel physics steps (measured slower; see the README's
"Performance" section for the figures).
"""

from __future__ import annotations

import multiprocessing as mp

import numpy as np

from nsbench import limit_math_threads
from nsbench.records import Rollouts


def _worker(conn, task, kwargs):
    limit_math_threads(force=True)
    from nsbench.envs.evaluator import PopulationEvaluator

    ev = PopulationEvaluator(task, **kwargs)
    conn.send(("ready", None))
    while True:
        msg = conn.recv()
        if msg is None:
            return
        try:
            conn.send(("ok", ev.run(*msg[0], **msg[1])))
        except Exception as exc:  # reported in the parent, with the worker's message
            conn.send(("error", f"{type(exc).__name__}: {exc}"))


class ParallelEvaluator:
    def __init__(self, task, workers: int, **kwargs):
        from nsbench.envs.evaluator import PopulationEvaluator

        self.local = PopulationEvaluator(task, **kwargs)  # policy, shapes; also runs tiny batches
        self.policy, self.length, self.bc_dim = self.local.policy, self.local.length, self.local.bc_dim
        ctx = mp.get_context("forkserver")
        self.conns, self.procs = [], []
        for _ in range(workers):
            parent, child = ctx.Pipe()
            p = ctx.Process(target=_worker, args=(child, task, kwargs), daemon=True)
            p.start()
            self.conns.append(parent)
            self.procs.append(p)
        for c in self.conns:
            c.recv()

    @property
    def behavior_dim(self) -> int:
        return self.local.behavior_dim

    def run(self, params, reset_seeds, noise_seeds=None, obs_norm=None, track_obs=False) -> Rollouts:
        params = np.atleast_2d(params)
        parts = [s for s in np.array_split(np.arange(len(params)), len(self.conns)) if len(s)]
        for conn, idx in zip(self.conns, parts):
            ns = None if noise_seeds is None else np.asarray(noise_seeds)[idx]
            conn.send(((params[idx], np.asarray(reset_seeds)[idx]), {"noise_seeds": ns, "obs_norm": obs_norm,
                                                                    "track_obs": track_obs}))
        results = []
        for conn in self.conns[: len(parts)]:
            status, value = conn.recv()
            if status != "ok":
                raise RuntimeError(f"evaluation worker failed: {value}")
            results.append(value)
        return Rollouts.concat(results)

    def close(self) -> None:
        for c in self.conns:
            try:
                c.send(None)
            except OSError:
                pass
        for p in self.procs:
            p.join(timeout=5)
            if p.is_alive():
                p.terminate()
