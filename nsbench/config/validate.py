"""Validate a composed config before any work: one line naming key, value and what is allowed.

Walks the schema (every key's own check, unknown keys named), then the rules that tie keys
together.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

from nsbench.config import schema
from nsbench.config.checks import ConfigError, Int, fail
from nsbench.config.identity import complete
from nsbench.envs.behaviors import AUTHORS_BC


def _walk(node: Mapping, section, prefix: str, where: str) -> None:
    """Each field's check; a key the section does not have is named as not belonging to it."""
    names = [f.name for f in dataclasses.fields(section)]
    extra = sorted(set(node) - set(names))
    if extra:
        fail(f"{prefix}{extra[0]}", node[extra[0]], f"not a key of {where}")
    for f in dataclasses.fields(section):
        k = f"{prefix}{f.name}"
        if f.name not in node:
            if f.metadata["added"]:
                continue  # a config written before the key existed: its default holds
            raise ConfigError(f"{k}: missing ({f.metadata['meaning']})")
        if f.metadata["check"] is not None:
            f.metadata["check"](k, node[f.name])


def validate(cfg: Mapping) -> None:
    """Raise ConfigError on the first bad value. `cfg` is the composed config (resolved)."""
    root = {k: v for k, v in cfg.items() if k != "hydra"}
    _walk(root, schema.Run, "", "the config (see nsbench/config/schema.py)")
    for name, section in schema.SECTIONS.items():
        if name not in cfg:
            continue  # an added section (older configs): _walk above already allowed it absent
        if not isinstance(cfg[name], Mapping):
            fail(name, cfg[name], f"must be a mapping of the {name} keys")
        _walk(cfg[name], section, f"{name}.", name)
    horizon = cfg["env"]["max_episode_steps"]
    Int(2, horizon, allowed=f"must be an integer in [2, {horizon}] (env.max_episode_steps is {horizon})")(
        "behavior.length", cfg["behavior"]["length"])
    n = cfg["es"]["population"]
    if cfg["es"]["mirrored"] and n % 2:
        fail("es.population", n, "must be even with es.mirrored=true (mirrored pairs)")
    _options(complete(cfg))
    _novelty(cfg)


def _options(cfg: Mapping) -> None:
    """Options that need another key set a certain way."""
    if cfg["policy"]["centre_action"] == "sample" and not cfg["policy"]["stochastic"]:
        fail("policy.centre_action", "sample", "needs policy.stochastic=true (a deterministic policy has no sample)")
    if cfg["behavior"]["characteristic"] == "authors" and cfg["env"]["bc"] not in AUTHORS_BC:
        fail("behavior.characteristic", "authors", f"env.bc={cfg['env']['bc']} has no authors' counterpart "
             f"(those that have: {', '.join(sorted(AUTHORS_BC))})")
    nov = cfg.get("novelty") or {}
    if nov.get("batch_order") == "fixed" and not nov.get("epochs_per_generation"):
        fail("novelty.batch_order", "fixed", "needs novelty.epochs_per_generation (passes in stored order)")


def _novelty(cfg: Mapping) -> None:
    """The novelty block must be the one the method scores with."""
    name = cfg["method"]["name"]
    kind = schema.METHOD_NOVELTY[name]
    nov = cfg.get("novelty")
    if kind is None:
        if nov is not None:
            fail("novelty", "set", f"method {name} uses no novelty; drop the novelty keys")
        return
    if nov is None:
        fail("novelty", None, f"method {name} needs novelty.kind={kind}")
    if not isinstance(nov, Mapping) or nov.get("kind") != kind:
        fail("novelty.kind", nov.get("kind") if isinstance(nov, Mapping) else nov, f"allowed are {kind}")
    _walk(nov, schema.NOVELTY_KINDS[kind], "novelty.", f"{kind} novelty (method {name})")
    if kind == "knn":
        k = nov["k"]
        Int(k, allowed=f"must be an integer >= novelty.k={k}")("novelty.archive_size", nov["archive_size"])
