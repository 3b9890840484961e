"""The Hydra entry point: validate the composed config, build the parts, run, write results."""

from __future__ import annotations

import logging
import shutil
import sys
import traceback
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

from nsbench import checkpoint, results
from nsbench.build import config_hash, make_evaluator, make_trainer
from nsbench.config import ConfigError, validate
from nsbench.progress import ProgressLine

log = logging.getLogger("nsbench")
CONF_DIR = str(Path(__file__).resolve().parent.parent / "conf")  # the top-level conf/ tree
TASK_STARTED = False  # set once Hydra hands us a config: errors before that are config errors


class CheckpointWriter:
    """Callback: the trainer's full state every `every` generations (atomic)."""

    def __init__(self, trainer, run_dir: Path, every: int, config_hash: str):
        self.trainer, self.path, self.every = trainer, Path(run_dir) / checkpoint.CHECKPOINT_FILE, every
        self.config_hash = config_hash

    def on_generation(self, record) -> None:
        if self.every and (record.generation + 1) % self.every == 0:
            checkpoint.save(self.path, {"config_hash": self.config_hash, **self.trainer.state_dict()})


def _discard_empty_run_dir(run_dir: Path) -> None:
    """A run that failed validation leaves nothing that could pass for a result."""
    leftovers = {p.name for p in run_dir.iterdir()} if run_dir.exists() else set()
    if leftovers <= {".hydra", "main.log"}:
        shutil.rmtree(run_dir, ignore_errors=True)


def run(cfg: dict, run_dir: Path, label: str = "", extra_callbacks=()) -> dict:
    """Run (or resume, or skip if already complete) one job in `run_dir`; returns run.json.
    extra_callbacks run after the run's own writers (the bench times generations with one)."""
    validate(cfg)
    run_dir = Path(run_dir)
    digest = config_hash(cfg)
    info = results.read_run_json(run_dir)
    if info and info.get("status") == "complete" and info.get("config_hash") == digest:
        log.info(f"{label}already complete: {run_dir}")
        return info

    evaluator = make_evaluator(cfg)
    trainer = make_trainer(cfg, evaluator)
    ckpt_path = run_dir / checkpoint.CHECKPOINT_FILE
    resumed = False
    if info and info.get("config_hash") == digest and ckpt_path.exists():
        state = checkpoint.load(ckpt_path)
        if state.get("config_hash") == digest:
            trainer.load_state_dict(state)
            resumed = True
            log.info(f"{label}resuming {run_dir} at generation {len(trainer.history)}")
    writer = results.RunWriter(run_dir, trainer.generations, digest)
    if resumed:
        writer.rewrite(trainer.history)
    callbacks = [writer, CheckpointWriter(trainer, run_dir, int(cfg["checkpoint_every"]), digest)]
    recorder = None
    if cfg["rerun"]["mode"] != "off":
        from nsbench.viz.rerun_recorder import RerunRecorder
        recorder = RerunRecorder.from_config(cfg, run_dir, behavior_length=evaluator.length,
                                             bc_dim=evaluator.bc_dim)
        callbacks.append(recorder)
    if not cfg["quiet"]:
        callbacks.append(ProgressLine(trainer.generations, cfg["progress_every"], label))
    trainer.callbacks = callbacks + list(extra_callbacks)
    try:
        trainer.run()
    except BaseException as exc:
        writer.fail(f"{type(exc).__name__}: {exc}")
        raise
    finally:
        if recorder is not None:
            recorder.close()
        close = getattr(evaluator, "close", None)
        if close:
            close()
    info = writer.finish(trainer.history)
    ckpt_path.unlink(missing_ok=True)  # the results are whole; the checkpoint has served
    if cfg.get("plot", True):
        from nsbench.viz.curve import plot_run

        plot_run(run_dir, f"{cfg['env']['name']} / {cfg['method']['name']} / seed {cfg['seed']} "
                          f"({cfg['generations']} generations)")
    log.info(f"{label}complete: final performance {info['final_performance']:.1f} "
             f"({results.FINAL_DEFINITION}); results in {run_dir}")
    return info


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="config")
def main(cfg: DictConfig):
    global TASK_STARTED
    TASK_STARTED = True
    hc = HydraConfig.get()
    run_dir = Path(hc.runtime.output_dir)
    multirun = hc.mode == RunMode.MULTIRUN
    label = f"[{hc.job.num}] " if multirun else ""
    try:
        plain = OmegaConf.to_container(cfg, resolve=True)
        return run(plain, run_dir, label)
    except ConfigError as exc:
        _discard_empty_run_dir(run_dir)
        print(f"nsbench: error: {exc}", file=sys.stderr)
        sys.exit(2)
    except Exception as exc:
        (run_dir / "error.txt").write_text(traceback.format_exc())
        if multirun:  # one failing grid point must not stop the sweep; run.json says failed
            log.error(f"{label}FAILED {run_dir}: {type(exc).__name__}: {exc}")
            return None
        print(f"nsbench: error: {type(exc).__name__}: {exc} (traceback in {run_dir / 'error.txt'})", file=sys.stderr)
        sys.exit(1)
