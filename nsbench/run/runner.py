"""One job in one run folder: skip it if complete, resume it from its checkpoint, or start it;
wire the writers, recorder and progress line to the trainer; finish or mark it failed.

Plain dicts in, run.json out: the Hydra adapter (cli.py), the bench and tests all call run().
"""

from __future__ import annotations

import logging
import time
from pathlib import Path

from nsbench.config import ConfigError, config_hash, upgrade, validate
from nsbench.core import kernels, seeding
from nsbench.core.final import FINAL_DEFINITION
from nsbench.results import integrity, run_folder
from nsbench.results.run_folder import ERROR_FILE, DamagedRun, kept_hash
from nsbench.run import build, provenance
from nsbench.run.behavior_log import BehaviorLog
from nsbench.run.checkpoint import CheckpointWriter, DamagedCheckpoint
from nsbench.run.lock import RunLock
from nsbench.run.progress import ProgressLine
from nsbench.run.stopping import Interrupted, StopOnSignal
from nsbench.run.writer import RunWriter

log = logging.getLogger("nsbench")


def run(cfg: dict, run_dir: Path, label: str = "", extra_callbacks=()) -> dict:
    """Run (or resume, or skip if already complete) one job in `run_dir`; returns run.json.
    extra_callbacks run after the run's own writers (the bench times generations with one)."""
    cfg, notices = upgrade(cfg)
    for notice in notices:
        log.warning(f"{label}{notice}")
    validate(cfg)
    check_kernels(cfg.get("kernels", "pinned"))
    if cfg.get("tracker"):
        from nsbench.run import trackers

        trackers.check(cfg)  # a missing library or an unreachable store: one line, before training
    run_dir = Path(run_dir)
    with RunLock(run_dir):  # one owner per folder: a second launch gets RunLocked
        return _run(cfg, run_dir, label, extra_callbacks)


def _run(cfg: dict, run_dir: Path, label: str, extra_callbacks) -> dict:
    done = completed(cfg, run_dir, label)
    if done is not None:
        return done
    session = RunSession(cfg, run_dir, label, build.make_evaluator(cfg), owns_evaluator=True)
    stop = StopOnSignal(session.checkpoints.save_now, label)
    session.trainer.callbacks += list(extra_callbacks) + [stop]
    # run.json's "interrupted" is written while the run still owns SIGTERM: a sweep's launcher repeats it
    # every second until its workers are gone, and one that came between the handler's end and the
    # record (loky's default handler: the worker's end) left a stopped run saying "running"
    with stop:
        try:
            session.trainer.run()
        except BaseException as exc:
            session.abort(exc)
            raise
    return session.complete()


def check_kernels(asked: str) -> None:
    """A run's kernels=... against this process's, chosen at start-up before numpy loaded
    (nsbench/core/kernels.py): a process pinned by choice runs no kernels=native config, nor the other way."""
    now = kernels.verify()
    if asked == now or (asked == "pinned" and kernels.unpinned()):
        return  # the same, or pinned asked for where it cannot be had (warned, recorded as native)
    raise ConfigError(f"kernels={asked}: this process computes with kernels={now}, chosen when nsbench was "
                      f"imported; pass kernels={asked} on the command line (one policy per launch) or set "
                      f"{kernels.POLICY_VARIABLE}={asked} before Python starts")


class OtherConfigRun(RuntimeError):
    """The folder keeps a run of another config (complete, or resumable): it is kept, this one is not run."""


class OtherKernelsRun(OtherConfigRun):
    """The folder keeps a resumable run begun under another kernel policy: resumed here it would go
    on with other numbers than the unbroken run's, so it is kept and not resumed."""


def kept_policy(info: dict) -> str:
    """The kernel policy a run folder's run was begun under (runs made before nsbench recorded one
    computed with the machine's own kernels: native)."""
    return (info.get("kernels") or {}).get("policy") or "native"


def completed(cfg: dict, run_dir: Path, label: str = "") -> dict | None:
    """run.json if the folder already holds this config's complete result (a relaunch trains nothing).
    A folder that keeps another config's run (nsbench/launch/relaunch.py stops a launch before this)
    raises OtherConfigRun rather than begin it again."""
    kept, digest = kept_hash(run_dir), config_hash(cfg)
    if kept is not None and kept != digest:
        raise OtherConfigRun(f"{run_dir} holds a run of another config (config_hash {kept}, this one {digest}): "
                             "it is kept, nothing was run; relaunch with the config it ran, or into another folder")
    try:
        info = run_folder.read_run_json(run_dir)
        if info and info.get("status") == "complete" and info.get("config_hash") == digest:
            integrity.check(Path(run_dir) / run_folder.METRICS_FILE, info)
            log.info(f"{label}already complete: {run_dir}")
            return info
    except DamagedRun as exc:
        set_aside(run_dir, exc, label, int(cfg["generations"]))
        return None
    if kept == digest and kept_policy(info) != kernels.verify():
        before, now = kept_policy(info), kernels.policy()
        where = (f"resume it on an x86-64 machine with AVX2 and FMA (here: {kernels.unpinned()})"
                 if before == "pinned" and kernels.unpinned() else f"resume it with kernels={before}")
        raise OtherKernelsRun(f"{run_dir} holds a run begun under kernels={before}, and this process computes with "
                              f"kernels={now}: resumed, it would not give the unbroken run's numbers; it is kept, "
                              f"nothing was run; {where}, or delete the folder to run it again under kernels={now}")
    return None


def set_aside(run_dir: Path, damage: DamagedRun, label: str, generations: int) -> None:
    """A run whose results are damaged is computed again from scratch; its files stay beside the new
    ones under a `.damaged-<time>` suffix (read by no loader), so nothing it wrote is lost."""
    stamp = time.strftime("%Y%m%d-%H%M%S")
    for name in (run_folder.RUN_FILE, run_folder.METRICS_FILE):
        if (run_dir / name).exists():
            (run_dir / name).replace(run_dir / f"{name}.damaged-{stamp}")
    log.warning(f"{label}{damage}: set aside as *.damaged-{stamp}; computing the run again (from its checkpoint "
                f"where one of this config loads, else all {generations} generations)")


class RunSession:
    """One run's trainer and the writers around it, resumed from its checkpoint if it has one:
    metrics.csv and run.json, checkpoints, the recorder, the behaviour log, the progress line.
    A lone run (run() above) and a fleet (fleet.py, many runs stepped together) both drive one;
    the caller steps the trainer, then calls complete() or abort()."""

    def __init__(self, cfg: dict, run_dir: Path, label: str, evaluator, owns_evaluator: bool):
        self.cfg, self.run_dir, self.label = cfg, Path(run_dir), label
        self.evaluator, self.owns_evaluator = evaluator, owns_evaluator
        digest = config_hash(cfg)
        info = run_folder.read_run_json(run_dir)
        self.trainer = trainer = build.make_trainer(cfg, evaluator)
        self.checkpoints = CheckpointWriter(trainer, run_dir, int(cfg["checkpoint_every"]), digest)
        try:
            # run.json gone (set aside as damaged): the checkpoint's own config hash decides
            resumed = bool(info is None or info.get("config_hash") == digest) and self.checkpoints.resume()
        except DamagedCheckpoint as exc:  # run.json says so, not "running", until someone deletes them
            run_folder.mark(run_dir, status="failed", error=str(exc))
            raise
        if resumed:
            log.info(f"{label}resuming {run_dir} at generation {len(trainer.history)}")
        self.writer = RunWriter(run_dir, trainer.generations, digest)  # wall_seconds counts from here on
        if resumed:
            self.writer.rewrite(trainer.history)
            self._note_other_kernels(info or {}, len(trainer.history))
            # every piece's commit kept, the first's on top: a resume never hides where a run began (a
            # run.json set aside as damaged: one earlier piece of unknown commit, so the run reads dirty)
            earlier = run_folder.pieces(info or {})
            now = dict(self.writer.info["pieces"][-1], from_generation=len(trainer.history))
            self.writer.record(pieces=earlier + [now], git_commit=earlier[0]["git_commit"],
                               git_dirty=any(p["git_dirty"] is not False for p in earlier + [now]))
        self.recorder = build.make_recorder(cfg, run_dir, evaluator, len(trainer.history) if resumed else 0)
        callbacks = [self.writer, self.checkpoints] + ([self.recorder] if self.recorder else [])
        self.trackers = None
        if cfg.get("tracker"):  # after the writer: they log the row it wrote
            from nsbench.run.trackers import Trackers

            self.trackers = Trackers(cfg, run_dir, self.writer, digest, history=trainer.history)
            callbacks.append(self.trackers)
        self.behaviors = None
        if cfg.get("save_behaviors"):
            self.behaviors = BehaviorLog(run_dir, evaluator.bc_dim, int(cfg["checkpoint_every"]),
                                         start=len(trainer.history) if resumed else 0)
            callbacks.append(self.behaviors)
        if not cfg["quiet"]:
            callbacks.append(ProgressLine(trainer.generations, cfg["progress_every"], label))
        trainer.callbacks = callbacks
        # this piece's start-up: its job's start to its first generation's start (the plan adds it per run;
        # the recorder's and trackers' build since the writer's is in wall_seconds too, a second at most)
        startup = provenance.startup_seconds()
        if startup is not None:
            pieces = self.writer.info["pieces"]
            self.writer.record(pieces=pieces[:-1] + [dict(pieces[-1], startup_seconds=startup)])

    def _note_other_kernels(self, before: dict, generation: int) -> None:
        """A run resumed under other floating-point kernels (another CPU: nsbench.core.kernels) goes on
        with numbers no unbroken run on either machine gives: say so, and keep the earlier kernels
        in run.json ("kernels_before", with the generation each stretch ended at)."""
        earlier = list(before.get("kernels_before", []))
        was, now = before.get("kernels") or {}, self.writer.info["kernels"]
        # the keys that decide the arithmetic and that both pieces recorded (older runs lack some, and a
        # run that trains no torch model has recorded torch's since 2026-12-25 only where torch was
        # loaded; another CPU's name under the same pinned kernels changes nothing)
        changed = [k for k in kernels.ARITHMETIC if k in was and k in now and was[k] != now[k]]
        if changed:
            earlier.append({"until_generation": generation, **was})
            changed = ", ".join(f"{k} {was[k]!r} -> {now.get(k)!r}" for k in changed)
            log.warning(f"{self.label}resuming under other floating-point kernels ({changed}): from generation "
                        f"{generation} on, this run's numbers are not those of an unbroken run on either machine")
        if earlier:
            self.writer.record(kernels_before=earlier)

    @property
    def done(self) -> bool:
        return len(self.trainer.history) >= self.trainer.generations

    def _close(self) -> None:
        """Close the writers around the trainer; the recording's failure is noted, not raised."""
        try:
            if self.behaviors is not None:
                self.behaviors.save()
        finally:
            problem = self.recorder.close() if self.recorder is not None else None
            if problem:
                log.warning(f"{self.label}the recording {self.recorder.path} is incomplete ({problem}); "
                            "the run's results are kept")
                self.writer.info["recording"] = f"incomplete ({problem})"
            if self.owns_evaluator:
                self.evaluator.close()

    def abort(self, exc: BaseException) -> None:
        """run.json says why the run stopped (interrupted runs resume from their checkpoint). Best
        effort: a full disk may refuse these writes too, and `exc` stays the error reported."""
        steps = [lambda: self._record_failure(exc), self._close,
                 lambda: self.writer.record() if "recording" in self.writer.info else None]  # the recording's note
        if self.trackers is not None:
            steps.append(lambda: self.trackers.finish(
                "interrupted" if isinstance(exc, (Interrupted, KeyboardInterrupt)) else "failed"))
        for step in steps:
            try:
                step()
            except Exception as later:  # noqa: BLE001 -- the first error is the one to report
                log.warning(f"{self.label}while stopping after {type(exc).__name__}: {type(later).__name__}: {later}")

    def _record_failure(self, exc: BaseException) -> None:
        if isinstance(exc, Interrupted):
            self.writer.fail(str(exc), status="interrupted")
        elif isinstance(exc, KeyboardInterrupt):
            self.writer.fail("stopped at once (a second Ctrl-C); the same command resumes from the last "
                             "checkpoint", status="interrupted")
        else:
            self.writer.fail(f"{type(exc).__name__}: {exc}")

    def evaluation(self) -> dict | None:
        """The final centre on the config's K evaluation episodes (evaluation.episodes), for run.json;
        None where it asks for none. Computed from the trained state, so a resume recomputes it bit for bit."""
        ev = self.cfg.get("evaluation") or {}
        k = int(ev.get("episodes", 0))
        if k == 0:
            return None
        seed = int(ev.get("seed", 0))
        returns = self.trainer.evaluate_centre(seeding.evaluation_seeds(seed, k))
        return {"episodes": k, "seed": seed, "returns": returns.tolist(), "mean": float(returns.mean())}

    def complete(self) -> dict:
        evaluation = self.evaluation()  # before the evaluator closes
        self._close()
        cfg, run_dir = self.cfg, self.run_dir
        info = self.writer.finish(self.trainer.history, evaluation)
        self.checkpoints.discard()
        (run_dir / ERROR_FILE).unlink(missing_ok=True)  # an earlier piece's failure, now resolved
        if cfg.get("plot", True):
            from nsbench.viz.curve import plot_run

            plot_run(run_dir / run_folder.METRICS_FILE, run_dir / run_folder.FIGURE_FILE,
                     f"{cfg['env']['name']} / {cfg['method']['name']} / seed {cfg['seed']} "
                     f"({cfg['generations']} generations)")
        if self.trackers is not None:
            self.trackers.finish("complete")
        on_k = f"; {evaluation['episodes']} evaluation episodes: {evaluation['mean']:.1f}" if evaluation else ""
        log.info(f"{self.label}complete: final performance {info['final_performance']:.1f} "
                 f"({FINAL_DEFINITION}{on_k}); results in {run_dir}")
        return info
