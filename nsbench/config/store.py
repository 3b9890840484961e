"""Hydra's side of the schema: the groups and defaults that come from schema.py, registered in
Hydra's ConfigStore, and compose_config() for code that builds a run without the CLI.

conf/config.yaml's defaults list starts with `nsbench_defaults` (the root's keys from the
schema); `novelty`, `pressure` and `rerun` options are the schema's dataclasses. Importing this
module registers them (the CLI does; so does compose_config).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from nsbench.config import schema
from nsbench.config.sweep_grid import tasks  # noqa: F401  (registers ${nsbench_tasks:...}, which conf/ uses)

_PACKAGE = Path(__file__).resolve().parents[1]
# conf/ ships inside an installed wheel (nsbench/conf); in a clone (editable install) it is the
# repository's top-level conf/ (facebookresearch/hydra#2125: configs must travel with the code)
CONF_DIR = _PACKAGE / "conf" if (_PACKAGE / "conf" / "config.yaml").exists() else _PACKAGE.parent / "conf"
# Left out of a sweep point's folder name: keys that are not part of a run's identity, and the
# groups the sweep's own folder already names (results/sweeps/<sweep>/<budget>).
# Hydra matches these keys exactly: a budget's own keys (e.g. budget.method_seeds=0,1 given to choose a
# sweep's seeds) are listed one by one, so a run's folder is the same whichever way its seeds were chosen.
OVERRIDE_DIRNAME_EXCLUDES = [*schema.PRESENTATION_KEYS, "sweep", "tune", "budget", "launcher", "hydra.launcher.n_jobs",
                             *(f"budget.{f.name}" for f in dataclasses.fields(schema.Budget)),
                             *(f"tracker.{name}.{f.name}" for name, section in schema.TRACKERS.items()
                               for f in dataclasses.fields(section))]


def register() -> None:
    cs = ConfigStore.instance()
    root = schema.root_defaults()
    # a task's keys that have defaults (trace_args, kwargs, paper_generations, ...): a task file of a
    # user's own may leave them out; the env group's file is merged over these
    root["env"] = {f.name: schema.default_of(f) for f in dataclasses.fields(schema.Env)
                   if schema.default_of(f) is not MISSING}
    root["novelty"] = None  # a method without a novelty kind in its yaml: reward only
    root["hydra"] = {"job": {"config": {"override_dirname": {"exclude_keys": OVERRIDE_DIRNAME_EXCLUDES}}}}
    cs.store(name="nsbench_defaults", node=root)
    for kind, section in schema.NOVELTY_KINDS.items():
        cs.store(group="novelty", name=kind, node=schema.defaults(section))
    for rule, pressure in schema.PRESSURE_RULES.items():
        cs.store(group="pressure", name=rule, node=schema.defaults(pressure))
    for mode in schema.RERUN_MODES:
        cs.store(group="rerun", name=mode, node=schema.defaults(schema.Rerun(mode=mode)))
    for name, section in schema.TRACKERS.items():  # tracker=[tensorboard,mlflow]: each under tracker.<name>
        cs.store(group="tracker", name=name, node={name: schema.defaults(section)})


def compose_config(overrides=(), config_dir: Path = CONF_DIR) -> dict:
    """The resolved config as plain data, exactly as `python -m nsbench OVERRIDES` would run it."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    with initialize_config_dir(config_dir=str(config_dir), version_base="1.3"):
        return OmegaConf.to_container(compose(config_name="config", overrides=list(overrides)), resolve=True)


register()


def method_options(config_dir: Path = CONF_DIR) -> dict:
    """{method option: its novelty kind or None} for every method/*.yaml of a config folder, as
    composed: the list of methods lives in the configs, not in the code."""
    return {p.stem: (compose_config([f"method={p.stem}"], config_dir).get("novelty") or {}).get("kind")
            for p in sorted((Path(config_dir) / "method").glob("*.yaml"))}
