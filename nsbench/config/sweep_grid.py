"""A sweep's grid as Hydra's basic sweeper expands it: each grid point's overrides, and the run
folder name Hydra gives it (hydra.job.override_dirname). Pure functions of a composed config,
below everything that records, packs or reports sweeps (sweep_summary.py, bundle.py, plan.py).
Only Hydra's public override parser is used.
"""

from __future__ import annotations

import itertools
from pathlib import Path

from hydra.core.override_parser.overrides_parser import OverridesParser
from omegaconf import DictConfig, OmegaConf

PAPER_SWEEPS = ("methods", "sparsity", "seq_length", "archive_size")  # behind the paper's claims 1-5 (the report)
DEFAULT_SUBDIR = "${hydra:job.override_dirname}"  # conf/config.yaml: a run's folder is named by its overrides


def tasks(*lists: str) -> str:
    """${nsbench_tasks:A,B}: comma-separated task lists joined, empty ones and repeats left out
    (the methods sweep: budget.sweep_envs, then budget.extra_envs)."""
    out = []
    for part in lists:
        for t in str(part or "").split(","):
            if t.strip() and t.strip() not in out:
                out.append(t.strip())
    return ",".join(out)


# registered wherever a sweep config is read (the CLI, packing, the plan): a saved multirun.yaml uses it
OmegaConf.register_new_resolver("nsbench_tasks", tasks, replace=True)


def _parser() -> OverridesParser:
    """Hydra's override parser, with the running app's config loader where there is one (a sweep
    over `glob(...)` needs it to list the group's options)."""
    from hydra.core.global_hydra import GlobalHydra

    loader = GlobalHydra.instance().config_loader() if GlobalHydra.instance().is_initialized() else None
    return OverridesParser.create(config_loader=loader)


def grid_points(config: DictConfig) -> list[list[str]]:
    """Each grid point's overrides, `key=value` strings, in the sweeper's order."""
    params = [f"{k}={v}" for k, v in (config.hydra.sweeper.get("params") or {}).items()]
    choices = {}
    for o in _parser().parse_overrides(params + typed_overrides(config)):
        key = o.get_key_element()
        values = list(o.sweep_string_iterator()) if o.is_sweep_override() else [o.get_value_element_as_str()]
        choices[key] = [f"{key}={v}" for v in values]
    return [list(point) for point in itertools.product(*choices.values())]


def typed_overrides(config: DictConfig) -> list[str]:
    """The launch's task overrides as typed, interpolations unresolved: what Hydra names folders by,
    and what a published bundle may keep (a resolved ${oc.env:...} is the launching user's setting)."""
    return [str(o) for o in OmegaConf.to_container(config.hydra.overrides.task, resolve=False)]


def dirname(point: list[str], exclude_keys, item_sep: str = ",", kv_sep: str = "=") -> str:
    """The folder name Hydra gives a grid point (hydra.job.override_dirname)."""
    parsed = OverridesParser.create().parse_overrides(point)
    lines = sorted(o.input_line for o in parsed if o.key_or_group not in set(exclude_keys))
    return item_sep.join(lines).replace("=", kv_sep)


def is_tuning(config: DictConfig) -> bool:
    """A tuning sweep (hydra/sweeper=nsbench_optuna): its points are the trials Optuna asks for,
    not a grid known in advance."""
    return str(config.hydra.sweeper.get("_target_", "")).endswith("OptunaSweeper")


def point_names(config: DictConfig) -> list[str]:
    """Every grid point's run folder name, as Hydra's override_dirname settings make it (a tuning
    sweep: the trials' run folders so far)."""
    if is_tuning(config):
        root = Path(str(config.hydra.sweep.dir))
        return sorted(p.parent.name for p in root.glob("*/run.json")) if root.exists() else []
    od = config.hydra.job.config.override_dirname
    return [dirname(p, list(od.exclude_keys), od.item_sep, od.kv_sep) for p in grid_points(config)]


def sweeps_in(config: DictConfig) -> list[str]:
    """budget.sweeps of a composed config (schema.Budget's default where its budget has none)."""
    from nsbench.config.checks import Subset

    value = OmegaConf.select(config, "budget.sweeps", default=",".join(PAPER_SWEEPS))
    Subset(PAPER_SWEEPS)("budget.sweeps", value)
    return [s.strip() for s in value.split(",")]
