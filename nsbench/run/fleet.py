"""Many runs of one task stepped together: each generation, every run's episodes go to one
evaluator call (one batch of worlds), then each run takes its own episodes back.

Why: one run's 51 episodes cannot fill a GPU, a sweep's grid points can (backend=mjx). On the
CPU backends a fleet is one process with one set of workers instead of a process per run.
Each run keeps its own ES, reward pressure, novelty scorer, RNG streams and run folder (a
runner.RunSession, as a lone run has), so its numbers are those of the same run alone: every
member's episode depends only on its own row, and the runs' novelty is scored and their AEs
trained in stacked batches whose arithmetic per run is the lone run's (novelty/together.py;
tests/run/test_fleet.py checks the whole run bit for bit on CPU).

Runs are grouped by what the evaluator is built from (task, backend, policy shape, BC); runs of
one group may be at different generations (resumed from different checkpoints) and finish at
different times. `launcher=fleet` (hydra_plugins/nsbench_fleet_launcher) calls run_fleet.
"""

from __future__ import annotations

import contextlib
import json
import logging
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from nsbench.config import ConfigError, complete, upgrade, validate
from nsbench.novelty.together import step_together
from nsbench.results.run_folder import ERROR_FILE
from nsbench.run import build
from nsbench.run.lock import RunLock, RunLocked
from nsbench.run.runner import OtherConfigRun, RunSession, check_kernels, completed
from nsbench.run.stopping import Interrupted, StopOnSignal

log = logging.getLogger("nsbench")


@dataclass
class FleetJob:
    cfg: dict
    run_dir: Path
    label: str = ""
    result: object = None        # run.json (a dict), or the exception the run ended with
    session: RunSession | None = field(default=None, repr=False)
    lock: RunLock | None = field(default=None, repr=False)
    hydra: object = field(default=None, repr=False)  # what a launcher needs back (its job's config)


def evaluator_key(cfg: dict) -> str:
    """What the evaluator of a run is built from: runs with the same key share one."""
    keep = {k: cfg[k] for k in ("env", "backend", "policy", "behavior", "workers")}
    keep["obs_norm"] = cfg["es"]["obs_norm"]  # a run without normalisation must not be clipped as one with it
    return json.dumps(keep, sort_keys=True, default=str)


def prepare(jobs: list[FleetJob]) -> list[FleetJob]:
    """Upgrade and validate every config first: a bad grid point stops the fleet before anything
    runs (ConfigError), as it stops a lone run."""
    for job in jobs:
        cfg, notices = upgrade(job.cfg)
        for notice in notices:
            log.warning(f"{job.label}{notice}")
        validate(cfg)
        check_kernels(cfg.get("kernels", "pinned"))  # the policy this process was started with
        if cfg.get("tracker"):  # a missing tracker library or unreachable store: one line, before training
            from nsbench.run import trackers

            trackers.check(cfg)
        job.cfg = complete(cfg)
    return jobs


def fleet_threads(jobs: list[FleetJob], threads: int | None = None) -> int:
    """Torch threads for this process's stacked novelty step (scoring and AE training of every
    run at once). None (the default): the CPUs this process may run on when every run's physics
    is on the JAX device (backend=mjx: the host's cores are otherwise idle), else 1, because on
    the CPU backends the evaluation workers hold the cores and one thread keeps every fleet run
    equal to the same run alone, bit for bit. Evaluation workers stay at one thread either way."""
    if threads is not None:
        if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
            raise ConfigError(f"hydra.launcher.threads={threads!r}: allowed: a whole number >= 1, or null "
                              "(the cores on backend=mjx, else 1)")
        return threads
    if jobs and all(job.cfg.get("backend") == "mjx" for job in jobs):
        return build.available_cpus()
    return 1


def run_fleet(jobs: list[FleetJob], on_done=None, timings: list | None = None,
              threads: int | None = None) -> list[FleetJob]:
    """Run every job (skip the complete ones, resume the checkpointed ones); on_done(job) as each
    one ends. A run that fails is marked failed in its folder and the others go on; a signal
    stops every run after the generation in progress, each with its checkpoint written.
    timings: gets (runs, seconds of the fleet generation, seconds of its evaluator call) per
    fleet generation (the bench's share outside the physics). threads: fleet_threads."""
    import torch

    groups: dict[str, list[FleetJob]] = {}
    n = fleet_threads(jobs, threads)
    for job in prepare(jobs):
        groups.setdefault(evaluator_key(job.cfg), []).append(job)
    before = torch.get_num_threads()
    torch.set_num_threads(n)
    try:
        for group in groups.values():
            _run_group(group, on_done or (lambda job: None), timings)
    finally:
        torch.set_num_threads(before)
    return jobs


def _run_group(group: list[FleetJob], on_done, timings) -> None:
    active, evaluator = [], None
    try:
        for job in group:
            try:
                job.lock = RunLock(job.run_dir).acquire()
            except RunLocked as exc:  # another launch runs this point: skip it, run the rest
                log.warning(f"{job.label}skipped: {exc}")
                job.result = exc
                on_done(job)
                continue
            try:
                job.result = completed(job.cfg, job.run_dir, job.label)
            except OtherConfigRun as exc:  # another config's run: kept as it is, this point fails
                log.error(f"{job.label}FAILED: {exc}")
                job.result = exc
                _release(job, on_done)
                continue
            if job.result is not None:
                _release(job, on_done)
                continue
            evaluator = evaluator or build.make_evaluator(job.cfg)  # a failure here stops the fleet
            try:
                job.session = RunSession(job.cfg, job.run_dir, job.label, evaluator, owns_evaluator=False)
            except Exception as exc:
                _fail(job, exc, on_done)
                continue
            active.append(job)
        if active:
            import torch

            log.info(f"fleet: {len(active)} runs of {active[0].cfg['env']['name']} stepped together "
                     f"(backend={active[0].cfg['backend']}, {torch.get_num_threads()} novelty threads)")
        _step_all(active, evaluator, on_done, timings)
    except BaseException as exc:
        for job in group:
            if job.result is None and job.session is not None:
                job.session.abort(exc)
            if job.result is None:
                job.result = exc
            if job.lock is not None:
                _release(job, on_done)
        raise
    finally:
        if evaluator is not None:
            evaluator.close()


def _step_all(active: list[FleetJob], evaluator, on_done, timings) -> None:
    stop = StopOnSignal(lambda: None, "fleet: ")  # only its flag: the checkpoints are written below
    with stop:
        while active:
            for job in active:
                if job.session.done:
                    _finish(job, on_done)
            active = [job for job in active if job.result is None]
            if active and stop.signum is not None:
                _interrupt(active, stop.signum, on_done)
                raise Interrupted(stop.signum, len(active[0].session.trainer.history) - 1)
            if active:
                t, runs = time.perf_counter(), len(active)
                active, t_eval = _generation(active, evaluator, on_done)
                if timings is not None:
                    timings.append((runs, time.perf_counter() - t, t_eval))


def _generation(active: list[FleetJob], evaluator, on_done) -> tuple[list[FleetJob], float]:
    """One generation of every active run through one evaluator call; returns the runs that go
    on and the seconds of the call."""
    pending = [job.session.trainer.ask(len(job.session.trainer.history)) for job in active]
    sizes = [len(p.args[0]) for p in pending]
    t = time.perf_counter()
    out = evaluator.run(*_joined_args(pending), **_joined_kwargs(pending, sizes))
    t_eval = time.perf_counter() - t
    bounds = np.cumsum([0] + sizes)
    parts = [out.take(slice(lo, hi)) for lo, hi in zip(bounds[:-1], bounds[1:])]
    trainers = [job.session.trainer for job in active]
    together = [i for i, t in enumerate(trainers) if not t.after_update]  # after_update: the trainer's own order
    members = [trainers[i].population_behaviors(parts[i]) for i in together]
    stacked = step_together([trainers[i].scorer for i in together], [b for b, _ in members],
                            [parts[i].behaviors for i in together],  # AEs of one shape stacked, the rest alone
                            [s for _, s in members], [parts[i].steps for i in together])
    scored = [None] * len(active)
    for i, step in zip(together, stacked):
        scored[i] = step
    going = []
    for job, p, part, novelty_step in zip(active, pending, parts, scored):
        if not p.kwargs.get("keep_qpos"):
            part.qpos = None  # kept for another run's replay: not this run's to log
        try:
            job.session.trainer.tell(p, part, t_eval, scored=novelty_step)
        except Exception as exc:  # this run fails (a NaN, say); the fleet goes on
            _fail(job, exc, on_done)
            continue
        going.append(job)
    later = [job for job in going if job.session.trainer.after_update]
    if later:  # es.centre_eval=after_update: every updated centre's episode in a second call
        centres = [job.session.trainer.ask_centre() for job in later]
        t = time.perf_counter()
        out = evaluator.run(*_joined_args(centres), **_joined_kwargs(centres, [1] * len(centres)))
        t_centre = time.perf_counter() - t
        t_eval += t_centre
        for i, (job, c) in enumerate(zip(later, centres)):
            part = out.take(slice(i, i + 1))
            if not c.kwargs.get("keep_qpos"):
                part.qpos = None
            try:
                job.session.trainer.tell_centre(c, part, t_centre)
            except Exception as exc:
                _fail(job, exc, on_done)
                going.remove(job)
    return going, t_eval


def _joined_args(pending):
    return np.vstack([p.args[0] for p in pending]), np.concatenate([p.args[1] for p in pending])


def _joined_kwargs(pending, sizes) -> dict:
    """Per-member arguments joined row by row; a run's observation statistics repeated over its rows."""
    kw = [p.kwargs for p in pending]
    noise = None
    if any(k["noise_seeds"] is not None for k in kw):
        noise = np.concatenate([k["noise_seeds"] if k["noise_seeds"] is not None else np.full(n, -1)
                                for k, n in zip(kw, sizes)])
    norm = None
    if kw[0]["obs_norm"] is not None:  # the group shares es.obs_norm, so all or none have statistics
        norm = tuple(np.concatenate([np.broadcast_to(k["obs_norm"][i], (n, len(k["obs_norm"][i])))
                                     for k, n in zip(kw, sizes)]) for i in (0, 1))
    return dict(noise_seeds=noise, obs_norm=norm, track_obs=any(k["track_obs"] for k in kw),
                keep_qpos=any(k.get("keep_qpos") for k in kw), generation=kw[0]["generation"])


def _finish(job: FleetJob, on_done) -> None:
    try:
        job.result = job.session.complete()
    except Exception as exc:
        job.result = exc
        log.error(f"{job.label}FAILED {job.run_dir}: {type(exc).__name__}: {exc}")
    _release(job, on_done)


def _fail(job: FleetJob, exc: Exception, on_done) -> None:
    log.error(f"{job.label}FAILED {job.run_dir}: {type(exc).__name__}: {exc}")
    if job.session is not None:
        job.session.abort(exc)
    else:  # as a lone run's: the traceback beside whatever the folder already holds
        with contextlib.suppress(OSError):  # best effort: a full disk refuses it too
            Path(job.run_dir, ERROR_FILE).write_text("".join(traceback.format_exception(exc)))
    job.result = exc
    _release(job, on_done)


def _interrupt(active: list[FleetJob], signum: int, on_done) -> None:
    for job in active:
        trainer = job.session.trainer
        job.session.checkpoints.save_now()
        exc = Interrupted(signum, len(trainer.history) - 1)
        job.session.abort(exc)
        job.result = exc
        _release(job, on_done)


def _release(job: FleetJob, on_done) -> None:
    if job.lock is not None:
        job.lock.release()
        job.lock = None
    on_done(job)
