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


class GroupedComposer:
    """compose_in_app for the many grid points of a sweep: Hydra builds the defaults list of each
    choice of config groups once (the costly part of a composition), and each point's plain values
    (novelty.sparsity=0.25) are set on a copy of it as Hydra itself sets them after its defaults
    (its own _apply_overrides_to_config, the same classification of overrides: hydra-core 1.3's). A
    sparsity sweep's plan composed 72 groups of points for 8 choices of groups. The results equal
    compose_in_app's point for point (tests/config/test_compose.py)."""

    def __init__(self):
        self._bases: dict[tuple[str, ...], DictConfig] = {}
        self._repos: dict[tuple[str, ...], object] = {}

    def __call__(self, overrides) -> dict:
        from hydra import compose
        from hydra._internal.config_loader_impl import ConfigLoaderImpl
        from hydra.core.global_hydra import GlobalHydra
        from hydra.core.override_parser.overrides_parser import OverridesParser
        from omegaconf import OmegaConf

        parsed = OverridesParser.create().parse_overrides(list(overrides))
        # the config groups Hydra's repository knows, with those a searchpath override adds (as a
        # composition with these overrides would have them), built once per searchpath
        search = tuple(o.input_line for o in parsed if o.key_or_group == "hydra.searchpath")
        if search not in self._repos:
            loader = GlobalHydra.instance().hydra.config_loader
            self._repos[search] = loader._parse_overrides_and_create_caching_repo("config", list(search))[1]
        values = [_is_value(o, self._repos[search]) for o in parsed]
        groups = tuple(o.input_line for o, value in zip(parsed, values) if not value)
        if groups not in self._bases:
            self._bases[groups] = compose(config_name="config", overrides=list(groups))
        cfg = copy.deepcopy(self._bases[groups])
        ConfigLoaderImpl._apply_overrides_to_config([o for o, value in zip(parsed, values) if value], cfg)
        return OmegaConf.to_container(cfg, resolve=True)


def _is_value(override, repo) -> bool:
    """A config override as Hydra's defaults list tells them (a dict, or a key that is no config
    group), but for hydra.* ones, which are composed whole (the base keeps no hydra node)."""
    if override.is_hydra_override() or override.is_sweep_override():
        return False
    return isinstance(override.value(), dict) or not repo.group_exists(override.key_or_group)
