"""One job in one run folder: skip it if complete, resume it from its checkpoint, or start it;
wire the writers, recorder and progress line to the trainer; finish or mark it failed.

Plain dicts in, run.json out: the Hydra adapter (cli.py), the bench and tests all call run().
"""

from __future__ import annotations

import logging
from pathlib import Path

from nsbench import build, results
from nsbench.behavior_log import BehaviorLog
from nsbench.checkpoint import CheckpointWriter
from nsbench.config import config_hash, upgrade, validate
from nsbench.lock import RunLock
from nsbench.progress import ProgressLine
from nsbench.stopping import Interrupted, StopOnSignal

log = logging.getLogger("nsbench")


def run(cfg: dict, run_dir: Path, label: str = "", extra_callbacks=()) -> dict:
    """Run (or resume, or skip if already complete) one job in `run_dir`; returns run.json.
    extra_callbacks run after the run's own writers (the bench times generations with one)."""
    cfg, notices = upgrade(cfg)
    for notice in notices:
        log.warning(f"{label}{notice}")
    validate(cfg)
    run_dir = Path(run_dir)
    with RunLock(run_dir):  # one owner per folder: a second launch gets RunLocked
        return _run(cfg, run_dir, label, extra_callbacks)


def _run(cfg: dict, run_dir: Path, label: str, extra_callbacks) -> dict:
    digest = config_hash(cfg)
    info = results.read_run_json(run_dir)
    if info and info.get("status") == "complete" and info.get("config_hash") == digest:
        log.info(f"{label}already complete: {run_dir}")
        return info

    evaluator = build.make_evaluator(cfg)
    trainer = build.make_trainer(cfg, evaluator)
    checkpoints = CheckpointWriter(trainer, run_dir, int(cfg["checkpoint_every"]), digest)
    resumed = bool(info and info.get("config_hash") == digest) and checkpoints.resume()
    if resumed:
        log.info(f"{label}resuming {run_dir} at generation {len(trainer.history)}")
    writer = results.RunWriter(run_dir, trainer.generations, digest)
    if resumed:
        writer.rewrite(trainer.history)
    recorder = build.make_recorder(cfg, run_dir, evaluator)
    callbacks = [writer, checkpoints] + ([recorder] if recorder else [])
    behaviors = None
    if cfg.get("save_behaviors"):
        behaviors = BehaviorLog(run_dir, evaluator.bc_dim, int(cfg["checkpoint_every"]),
                                start=len(trainer.history) if resumed else 0)
        callbacks.append(behaviors)
    if not cfg["quiet"]:
        callbacks.append(ProgressLine(trainer.generations, cfg["progress_every"], label))
    stop = StopOnSignal(checkpoints.save_now, label)
    trainer.callbacks = callbacks + list(extra_callbacks) + [stop]
    try:
        with stop:
            trainer.run()
    except Interrupted as exc:
        writer.fail(str(exc), status="interrupted")
        raise
    except KeyboardInterrupt:
        writer.fail("stopped at once (a second Ctrl-C); the same command resumes from the last checkpoint",
                    status="interrupted")
        raise
    except BaseException as exc:
        writer.fail(f"{type(exc).__name__}: {exc}")
        raise
    finally:
        if behaviors is not None:
            behaviors.save()
        if recorder is not None:
            recorder.close()
        evaluator.close()
    info = writer.finish(trainer.history)
    checkpoints.discard()
    if cfg.get("plot", True):
        from nsbench.viz.curve import plot_run

        plot_run(run_dir, f"{cfg['env']['name']} / {cfg['method']['name']} / seed {cfg['seed']} "
                          f"({cfg['generations']} generations)")
    log.info(f"{label}complete: final performance {info['final_performance']:.1f} "
             f"({results.FINAL_DEFINITION}); results in {run_dir}")
    return info
