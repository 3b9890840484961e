"""What a launch must not do to the folders earlier launches left, checked before Hydra writes
any job's .hydra/ (a Hydra callback's work: nsbench/launch/folders.py), each a one-line error, exit 2:

- begin again, under its old folder name, a run of another config that a folder keeps (complete,
  or resumable from its checkpoint): a config file or a key left out of the folder names changed
  under a relaunched sweep. Hydra would overwrite that run's .hydra/config.yaml and the run
  would start from nothing;
- launch one of the paper's sweeps at a budget that does not define it (budget.sweeps: long runs
  the methods sweep only), 500-generation grids nobody asked for.
"""

from __future__ import annotations

import copy
import sys
from pathlib import Path

from omegaconf import DictConfig

from nsbench.config.compose import hydra_config
from nsbench.results.run_folder import kept_hash


def _hash(cfg: dict) -> str:
    from nsbench.config import config_hash, upgrade

    return config_hash(upgrade(cfg)[0])  # as the runner computes it


def other_config_runs(config: DictConfig, compose) -> list[tuple[str, str, str]]:
    """(folder, its run's hash, this launch's hash) for each grid point whose folder keeps a run
    of another config. `compose(overrides)` -> one point's plain config; one composition per
    group of points that differ only in the seed, recomposed exactly before a point is named."""
    from omegaconf import OmegaConf

    from nsbench.config.sweep_grid import DEFAULT_SUBDIR, grid_points, is_tuning, point_names

    sweep_dir = Path(str(config.hydra.sweep.dir))
    if is_tuning(config) or not any(kept_hash(p.parent) for p in sweep_dir.glob("*/run.json")):
        return []  # nothing kept here (Optuna's sweeper checks its own study's config)
    subdir = OmegaConf.to_container(config.hydra.sweep, resolve=False).get("subdir")
    if subdir != DEFAULT_SUBDIR:
        raise ValueError(f"hydra.sweep.subdir={subdir} is not {DEFAULT_SUBDIR}, so which folder a point "
                         "uses is unknown here")
    found, groups = [], {}
    for point, name in zip(grid_points(config), point_names(config)):
        kept = kept_hash(sweep_dir / name)
        if kept is None:
            continue
        rest = tuple(o for o in point if not o.startswith("seed="))
        if rest not in groups:
            groups[rest] = compose(list(rest))
        seeds = [o.split("=", 1)[1] for o in point if o.startswith("seed=")]
        digest = _hash({**groups[rest], "seed": int(seeds[-1])} if seeds else groups[rest])
        if digest != kept and (digest := _hash(compose(point))) != kept:
            found.append((str(sweep_dir / name), kept, digest))
    return found


def _error(message: str) -> None:
    print(f"nsbench: error: {message}", file=sys.stderr)
    sys.exit(2)


def _refuse(folder: str, kept: str, digest: str, more: int = 0) -> None:
    others = f" (and {more} more folders)" if more else ""
    _error(f"{folder} holds a run of another config (config_hash {kept}; this launch's is {digest}){others}; "
           f"relaunch with the config it ran (its overrides: {folder}/.hydra/overrides.yaml), or launch into "
           "another folder (hydra.sweep.dir=... or hydra.run.dir=...); nothing was run")


def _cannot(where, exc: Exception) -> None:
    first = (str(exc).strip().splitlines() or [""])[0]
    _error(f"cannot compare this launch's configs with the runs {where} keeps ({type(exc).__name__}: {first}); "
           "launch into another folder (hydra.sweep.dir=... or hydra.run.dir=...); nothing was run")


def check_budget(config: DictConfig) -> None:
    """A paper sweep the budget does not define (budget.sweeps): refused before its folder is made."""
    from nsbench.config.sweep_grid import PAPER_SWEEPS, sweeps_in
    from nsbench.results.run_folder import sweep_in

    sweep, defined = sweep_in(config.hydra.overrides.task), sweeps_in(config)
    if sweep in PAPER_SWEEPS and sweep not in defined:
        defined = ",".join(defined)
        _error(f"+sweep={sweep}: budget={config.budget.name} does not define it (budget.sweeps: {defined}); "
               f"run it at a budget that does, or add it: 'budget.sweeps=\"{defined},{sweep}\"'")


def check_sweep(config: DictConfig) -> None:
    from nsbench.config.compose import GroupedComposer

    try:
        with hydra_config(config):
            found = other_config_runs(config, GroupedComposer())
    except Exception as exc:  # noqa: BLE001 -- unchecked is not safe: say so and run nothing
        _cannot(config.hydra.sweep.dir, exc)
    if found:
        _refuse(*found[0], more=len(found) - 1)


def check_run(config: DictConfig) -> None:
    from omegaconf import OmegaConf, open_dict

    run_dir = Path(str(config.hydra.run.dir))
    try:
        kept = kept_hash(run_dir)
        if kept is None:
            return
        with hydra_config(config):
            task = copy.deepcopy(config)
            with open_dict(task):
                del task["hydra"]
            digest = _hash(OmegaConf.to_container(task, resolve=True))
    except Exception as exc:  # noqa: BLE001
        _cannot(run_dir, exc)
    if digest != kept:
        _refuse(str(run_dir), kept, digest)
