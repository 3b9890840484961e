"""Persistent worker processes, each owning a contiguous slice of the population.

Every member's episode depends only on its own parameters and seeds, so the merged result is
identical for any number of workers, and a worker that dies (the OOM killer's kill -9, say) is
replaced and its members recomputed with no number of the run changed. Workers are started
once per run (forkserver), keep their MuJoCo batch between generations, and exchange only
parameters in and plain arrays out. They leave signals to the run (which stops cleanly after
the generation in progress) and end quietly when the run is gone.

Processes rather than the MuJoCo batch's own threads: with threads, the policy forward and the
numpy kernels run serially between the parallel physics steps (measured slower; the figures are in
docs/manual/performance.md).
"""

from __future__ import annotations

import contextlib
import logging
import multiprocessing as mp
import signal
import threading
from multiprocessing.connection import wait

import numpy as np

from nsbench.core.records import Rollouts
from nsbench.core.threads import limit_math_threads

log = logging.getLogger("nsbench")
MAX_DEATHS = 3  # worker deaths in one generation before the run stops
# what stops a run (nsbench/run/stopping.py): SLURM's `--signal` and `scancel --signal` reach every
# process of the job step, and a worker killed by USR2 (its default action) was a lost worker
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGUSR2)


class WorkerLost(RuntimeError):
    """Evaluation workers kept dying: names the worker, the signal and the generation."""


def _worker(conn, task, kwargs):
    limit_math_threads(force=True)
    for stop in STOP_SIGNALS:  # Ctrl-C, SLURM's SIGTERM and submitit's USR2 reach the whole
        signal.signal(stop, signal.SIG_IGN)  # group (or job step): the run decides when to stop
    from nsbench.envs.evaluator import PopulationEvaluator

    try:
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
    except (EOFError, BrokenPipeError, ConnectionResetError):
        return  # the run is gone: nothing to report to, nothing to print


def _death(proc) -> str:
    code = proc.exitcode
    if code is not None and code < 0:
        return f"signal {-code} ({signal.Signals(-code).name})"
    return f"exit code {code}"


@contextlib.contextmanager
def _forkserver_ignores_stop_signals():
    """The forkserver (started with the first worker) inherits SIGINT, SIGTERM and SIGUSR2 ignored: a
    SIGTERM to the whole process group (kill -TERM -PGID, SLURM) must not kill it, because then
    every worker's sentinel reads as dead, and replacing one fails. The run itself decides when
    to stop (stopping.py); the workers ignore these signals anyway."""
    main = threading.current_thread() is threading.main_thread()
    saved = {s: signal.signal(s, signal.SIG_IGN) for s in STOP_SIGNALS} if main else {}
    try:
        yield
    finally:
        for s, handler in saved.items():
            signal.signal(s, handler)


class ParallelEvaluator:
    def __init__(self, task, workers: int, **kwargs):
        from nsbench.envs.evaluator import PopulationEvaluator

        self.local = PopulationEvaluator(task, **kwargs)  # policy, shapes; also runs tiny batches
        self.policy, self.length, self.bc_dim = self.local.policy, self.local.length, self.local.bc_dim
        self.task, self.kwargs = task, kwargs
        self.ctx = mp.get_context("forkserver")
        self.conns, self.procs = [None] * workers, [None] * workers
        with _forkserver_ignores_stop_signals():
            for w in range(workers):
                self._start(w, wait_ready=False)
        for c in self.conns:
            c.recv()

    def _start(self, w: int, wait_ready: bool = True) -> None:
        parent, child = self.ctx.Pipe()
        p = self.ctx.Process(target=_worker, args=(child, self.task, self.kwargs), daemon=True)
        p.start()
        child.close()
        self.conns[w], self.procs[w] = parent, p
        if wait_ready:
            parent.recv()

    @property
    def behavior_dim(self) -> int:
        return self.local.behavior_dim

    def scene(self):
        return self.local.scene()

    @property
    def sample_times(self):
        return self.local.sample_times

    @property
    def bc_labels(self):
        return self.local.bc_labels

    @property
    def trace_labels(self):
        return self.local.trace_labels

    def run(self, params, reset_seeds, noise_seeds=None, obs_norm=None, track_obs=False,
            generation=None, keep_qpos=False) -> Rollouts:
        params = np.atleast_2d(params)
        parts = [s for s in np.array_split(np.arange(len(params)), len(self.conns)) if len(s)]
        jobs = {}
        for w, idx in enumerate(parts):
            ns = None if noise_seeds is None else np.asarray(noise_seeds)[idx]
            norm = obs_norm
            if norm is not None and np.ndim(norm[0]) == 2:  # per-member statistics (a fleet's runs)
                norm = (norm[0][idx], norm[1][idx])
            jobs[w] = ((params[idx], np.asarray(reset_seeds)[idx]), {"noise_seeds": ns, "obs_norm": norm,
                                                                     "track_obs": track_obs, "keep_qpos": keep_qpos})
            self._send(w, jobs[w])
        results, deaths = {}, 0
        while len(results) < len(jobs):
            pending = [w for w in jobs if w not in results]
            wait([self.conns[w] for w in pending] + [self.procs[w].sentinel for w in pending])
            for w in pending:
                reply = self._reply(w)
                if reply is not None:
                    status, value = reply
                    if status != "ok":
                        raise RuntimeError(f"evaluation worker failed: {value}")
                    results[w] = value
                elif not self.procs[w].is_alive():
                    deaths += 1
                    deaths = self._replace(w, deaths, generation)
                    self._send(w, jobs[w])
        return Rollouts.concat([results[w] for w in sorted(results)])

    def _send(self, w: int, job) -> None:
        try:
            self.conns[w].send(job)
        except OSError:  # a dead worker's pipe: its sentinel says so and it is replaced
            pass

    def _reply(self, w: int):
        """The worker's answer if one is waiting (it may have answered, then died), else None."""
        try:
            return self.conns[w].recv() if self.conns[w].poll() else None
        except (EOFError, OSError):
            return None

    def _replace(self, w: int, deaths: int, generation) -> int:
        proc = self.procs[w]
        proc.join(timeout=1)
        what = f"worker {w} (pid {proc.pid}) died: {_death(proc)}"
        where = f"generation {generation}" if generation is not None else "this generation"
        if deaths >= MAX_DEATHS:
            raise WorkerLost(f"{what}, {deaths} worker deaths in {where}")
        self._start(w)
        log.warning(f"{what}; restarted, {where} recomputed")
        return deaths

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
