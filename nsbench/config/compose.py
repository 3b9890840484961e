"""Composing configs the way a launch does, for code that needs a sweep's grid or a budget's sweeps
without launching it (the sweep summary, the plan, the relaunch checks, the report's coverage)."""

from __future__ import annotations

import contextlib
import copy

from omegaconf import DictConfig

from nsbench.config.sweep_grid import point_names, sweeps_in


def expected_points(sweep: str, budget: str, overrides=()) -> list[str]:
    """The run folder names of a sweep's whole grid at a budget, composed from its config as
    `python -m nsbench +sweep=SWEEP budget=BUDGET OVERRIDES` would launch it (whatever subset
    an earlier launch ran)."""
    from hydra import compose, initialize_config_dir

    from nsbench.config.store import CONF_DIR

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        config = compose(config_name="config", overrides=[f"+sweep={sweep}", f"budget={budget}", *overrides],
                         return_hydra_config=True)
    return point_names(config)


def budget_sweeps(budget: str) -> list[str]:
    """The paper's sweeps a budget defines (budget.sweeps: budget=long runs the methods sweep only),
    so a report at that budget neither launches nor waits for the others."""
    from hydra import compose, initialize_config_dir
    from hydra.errors import MissingConfigException

    from nsbench.config.checks import ConfigError
    from nsbench.config.store import CONF_DIR

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        try:
            config = compose(config_name="config", overrides=[f"budget={budget}"])
        except MissingConfigException:
            names = sorted(p.stem for p in (CONF_DIR / "budget").glob("*.yaml"))
            raise ConfigError(f"budget={budget}: allowed are {', '.join(names)}") from None
    return sweeps_in(config)


@contextlib.contextmanager
def hydra_config(config: DictConfig):
    """Hydra sets its config per job; a callback before the jobs sets (a copy of) the launch's own
    while it composes, so a key read from it (launcher=slurm's workers:
    ${hydra:launcher.cpus_per_task}) resolves; then leaves it as it was."""
    from hydra.core.hydra_config import HydraConfig

    if HydraConfig.initialized():
        yield
        return
    HydraConfig.instance().set_config(copy.deepcopy(config))
    try:
        yield
    finally:
        HydraConfig.instance().cfg = None


def compose_in_app(overrides) -> dict:
    """One grid point's plain config, composed by the running Hydra app (a sweep's callback)."""
    from hydra import compose
    from omegaconf import OmegaConf

    return OmegaConf.to_container(compose(config_name="config", overrides=list(overrides)), resolve=True)
