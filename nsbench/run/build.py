"""Turn a validated plain-dict config into a run's parts: evaluator, trainer, recorder. No
Hydra in here, so tests and notebooks can build a run from a dict."""

from __future__ import annotations

import os
from pathlib import Path

from nsbench.config import complete
from nsbench.core import seeding
from nsbench.envs.tasks import TaskSpec
from nsbench.method.es import ES
from nsbench.method.normalizer import NoNormalizer, ObsNormalizer
from nsbench.method.optim import OPTIMIZERS
from nsbench.method.pressure import RewardPressure
from nsbench.method.shaping import authors_centred_ranks, centred_ranks
from nsbench.method.trainer import Trainer
from nsbench.novelty.base import NoNovelty

AUTO_MIN_MEMBER_STEPS = 10_000  # below this per generation, starting workers costs more than they save


def task_spec(cfg: dict) -> TaskSpec:
    e = cfg["env"]  # early_stop_return and paper_generations are the evaluator's and the budget's
    return TaskSpec(name=e["name"], gym_id=e["gym_id"], max_episode_steps=int(e["max_episode_steps"]),
                    bc=e["bc"], trace=e.get("trace"), trace_args=dict(e.get("trace_args") or {}),
                    kwargs=dict(e.get("kwargs") or {}))


def available_cpus() -> int:
    """The CPUs this process may run on (its affinity: a SLURM or taskset allocation)."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def resolve_workers(cfg: dict) -> int:
    """`workers=auto`: the CPUs this process may run on (its affinity: a SLURM or taskset
    allocation, not the whole node), so a lone run uses every core it was given and no more;
    one process when a generation is too small to pay for workers (the smoke budget)."""
    workers = cfg.get("workers", 1)
    if cfg.get("backend") == "mjx":  # one process drives the device
        return 1
    if workers != "auto":
        return int(workers)
    cpus = available_cpus()
    member_steps = (int(cfg["es"]["population"]) + 1) * int(cfg["env"]["max_episode_steps"])
    return cpus if member_steps >= AUTO_MIN_MEMBER_STEPS else 1


def make_evaluator(cfg: dict):
    from nsbench.envs.evaluator import PopulationEvaluator

    cfg = complete(cfg)
    task, b = task_spec(cfg), cfg["behavior"]
    check_bc(task, b["characteristic"])
    kwargs = dict(behavior_length=b["length"], horizon=task.max_episode_steps,
                  hidden=tuple(cfg["policy"]["hidden"]), stochastic=cfg["policy"]["stochastic"],
                  backend=cfg["backend"], characteristic=b["characteristic"], sampling=b["sampling"],
                  early_stop_return=cfg["env"]["early_stop_return"])
    if cfg["backend"] == "mjx":
        from nsbench.envs.eval_mjx import MJXEvaluator
        return MJXEvaluator(task, **kwargs)
    workers = resolve_workers(cfg)
    if workers > 1:
        from nsbench.envs.parallel import ParallelEvaluator
        return ParallelEvaluator(task, workers=workers, **kwargs)
    return PopulationEvaluator(task, **kwargs)


def check_bc(task, characteristic: str) -> None:
    """A BC whose assumptions about the model (the slide joints it reads) do not hold: one line."""
    from nsbench.config import ConfigError
    from nsbench.envs.behaviors import AUTHORS_BC, BC_FUNCTIONS

    name = task.bc if characteristic == "paper" else AUTHORS_BC.get(task.bc, task.bc)
    bc = BC_FUNCTIONS.get(name)
    if bc is None or not bc.slides:
        return
    env = task.make()
    try:
        problem = bc.problem(env.model)
    finally:
        env.close()
    if problem:
        raise ConfigError(f"env.bc={task.bc}: {problem} ({task.gym_id}); choose a BC that fits its joints, or "
                          "register one of your own in nsbench/envs/behaviors.py")


def make_scorer(cfg: dict, dim: int):
    """The method's novelty scorer (NoNovelty for ES); its keys are the config's novelty keys."""
    nov = cfg.get("novelty")
    if nov is None:
        return NoNovelty()
    args = {k: v for k, v in nov.items() if k != "kind"}
    if nov["kind"] == "knn":
        from nsbench.novelty.knn import KNNNovelty
        return KNNNovelty(dim, **args)
    if args.pop("buffer", "archive") == "online":  # no buffer: one generation, its members and its centre
        args["archive_size"] = int(cfg["es"]["population"]) + 1
    seed = seeding.int_seed(cfg["seed"], 0, 0, seeding.NOVELTY_MODEL)
    if nov["kind"] == "seq_ae":
        from nsbench.envs.behaviors import sample_steps
        from nsbench.novelty.sequence import SeqAENovelty
        samples = sample_steps(int(cfg["env"]["max_episode_steps"]), int(cfg["behavior"]["length"]))
        return SeqAENovelty(dim, samples, **args, seed=seed)
    from nsbench.novelty.autoencoder import AENovelty
    return AENovelty(dim, **{**args, "hidden": tuple(args["hidden"])}, seed=seed)


def make_ranks(cfg: dict):
    """Centred ranks with ties averaged, or the authors' tie rule."""
    es = cfg["es"]
    if es["ranks"] == "average":
        return centred_ranks
    return authors_centred_ranks


def make_trainer(cfg: dict, evaluator=None, callbacks=()) -> Trainer:
    cfg = complete(cfg)
    evaluator = evaluator or make_evaluator(cfg)
    policy = evaluator.policy
    es_cfg = cfg["es"]
    theta0 = policy.init_params(seeding.rng(cfg["seed"], 0, 0, seeding.POLICY_INIT))
    es = ES(theta0, seed=cfg["seed"], sigma=es_cfg["sigma"], population=es_cfg["population"],
            mirrored=es_cfg["mirrored"], optimizer=OPTIMIZERS[es_cfg["optimizer"]](lr=es_cfg["lr"]),
            weight_decay=es_cfg["weight_decay"], layer_slices=policy.layer_slices, update=es_cfg["update"])
    return Trainer(es=es, evaluate=evaluator.run, pressure=RewardPressure(**cfg["pressure"]),
                   generations=int(cfg["generations"]), seed=int(cfg["seed"]),
                   scorer=make_scorer(cfg, evaluator.behavior_dim),
                   normalizer=ObsNormalizer(policy.obs_dim) if es_cfg["obs_norm"] else NoNormalizer(),
                   stochastic=bool(cfg["policy"]["stochastic"]), centre_action=cfg["policy"]["centre_action"],
                   ranks=make_ranks(cfg), centre_eval=es_cfg["centre_eval"], callbacks=list(callbacks))


def make_recorder(cfg: dict, run_dir: Path, evaluator, resumed_at: int = 0):
    """The Rerun recorder (None for rerun=off, which never imports rerun), with the task's scene for
    the 3-D replay and the labels of its plots. Application id from
    the sweep (or 'runs'), recording id from the run folder's name, so recordings of one sweep
    open side by side in one viewer."""
    if cfg["rerun"]["mode"] == "off":
        return None
    from nsbench.results.run_folder import sweep_group
    from nsbench.viz.rerun_recorder import RerunRecorder, sanitize

    run_dir = Path(run_dir)
    group = sweep_group(run_dir)
    opts = cfg["rerun"]
    return RerunRecorder(run_dir=run_dir, application_id=sanitize(f"nsbench_{group}"),
                         recording_id=sanitize(run_dir.name), bc_dim=evaluator.bc_dim,
                         behavior_length=evaluator.length, **opts,
                         scene=evaluator.scene(), generations=int(cfg["generations"]),
                         sample_times=evaluator.sample_times, bc_labels=evaluator.bc_labels,
                         trace_labels=evaluator.trace_labels, resumed_at=resumed_at)
