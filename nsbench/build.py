"""Turn a validated plain-dict config into the trainer's parts. No Hydra in here, so tests and
notebooks can build a run from a dict."""

from __future__ import annotations

import hashlib
import json
import os

from nsbench import seeding
from nsbench.envs.evaluator import PopulationEvaluator
from nsbench.envs.tasks import TaskSpec
from nsbench.es import ES
from nsbench.normalizer import ObsNormalizer
from nsbench.novelty import AENovelty, KNNNovelty
from nsbench.pressure import RewardPressure
from nsbench.trainer import Trainer

# Keys that change how a run is shown, never what it computes.
PRESENTATION_KEYS = ("quiet", "progress_every", "rerun", "workers", "hydra", "checkpoint_every", "plot", "launcher")


def config_hash(cfg: dict) -> str:
    """Identity of a run: the resolved config without presentation keys."""
    core = {k: v for k, v in cfg.items() if k not in PRESENTATION_KEYS}
    return hashlib.sha256(json.dumps(core, sort_keys=True, default=str).encode()).hexdigest()[:16]


def task_spec(cfg: dict) -> TaskSpec:
    e = cfg["env"]
    return TaskSpec(name=e["name"], gym_id=e["gym_id"], max_episode_steps=int(e["max_episode_steps"]),
                    bc=e["bc"], trace=e.get("trace"), trace_args=dict(e.get("trace_args") or {}),
                    kwargs=dict(e.get("kwargs") or {}))


AUTO_MIN_MEMBER_STEPS = 10_000  # below this per generation, worker start-up (~0.75 s) outweighs them


def resolve_workers(cfg: dict) -> int:
    """`workers=auto`: the CPUs this process may run on (its affinity: a SLURM or taskset
    allocation, not the whole node), so a lone run uses every core it was given and no more;
    one process when a generation is too small to pay for workers (the smoke budget)."""
    workers = cfg.get("workers", 1)
    if workers != "auto":
        return int(workers)
    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    member_steps = (int(cfg["es"]["population"]) + 1) * int(cfg["env"]["max_episode_steps"])
    return cpus if member_steps >= AUTO_MIN_MEMBER_STEPS else 1


def make_evaluator(cfg: dict):
    task = task_spec(cfg)
    kwargs = dict(behavior_length=cfg["behavior"]["length"], horizon=task.max_episode_steps,
                  hidden=tuple(cfg["policy"]["hidden"]), stochastic=cfg["policy"]["stochastic"],
                  backend=cfg["backend"])
    workers = resolve_workers(cfg)
    if workers > 1:
        from nsbench.envs.parallel import ParallelEvaluator
        return ParallelEvaluator(task, workers=workers, **kwargs)
    return PopulationEvaluator(task, **kwargs)


def make_novelty(cfg: dict, dim: int):
    nov = cfg.get("novelty")
    if nov is None:
        return None
    if nov["kind"] == "knn":
        return KNNNovelty(dim, k=nov["k"], archive_size=nov["archive_size"], metric=nov["metric"])
    return AENovelty(dim, hidden=tuple(nov["hidden"]), sparsity=nov["sparsity"], buffer_size=nov["archive_size"],
                     batch_size=nov["batch_size"], lr=nov["lr"], steps_per_generation=nov["steps_per_generation"],
                     epochs_per_generation=nov["epochs_per_generation"], reset_optimizer=nov["reset_optimizer"],
                     seed=seeding.int_seed(cfg["seed"], 0, 0, seeding.NOVELTY_MODEL))


def make_trainer(cfg: dict, evaluator=None, callbacks=()) -> Trainer:
    evaluator = evaluator or make_evaluator(cfg)
    policy = evaluator.policy
    es_cfg = cfg["es"]
    theta0 = policy.init_params(seeding.rng(cfg["seed"], 0, 0, seeding.POLICY_INIT))
    es = ES(theta0, seed=cfg["seed"], sigma=es_cfg["sigma"], lr=es_cfg["lr"], population=es_cfg["population"],
            mirrored=es_cfg["mirrored"], optimizer=es_cfg["optimizer"], weight_decay=es_cfg["weight_decay"],
            layer_slices=policy.layer_slices, layerwise=es_cfg["layerwise"])
    p = cfg["pressure"]
    pressure = RewardPressure(initial=p["initial"], adapt=p["adapt"], delta=p["delta"], patience=p["patience"])
    return Trainer(es=es, evaluate=evaluator.run, pressure=pressure, generations=int(cfg["generations"]),
                   seed=int(cfg["seed"]), novelty=make_novelty(cfg, evaluator.behavior_dim),
                   normalizer=ObsNormalizer(policy.obs_dim) if es_cfg["obs_norm"] else None,
                   stochastic=bool(cfg["policy"]["stochastic"]), callbacks=list(callbacks))
