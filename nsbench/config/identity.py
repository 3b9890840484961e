"""A run's identity: what it computes, hashed. Decides "already complete" (a relaunched sweep
skips it) and which checkpoint a run resumes; must never move for runs already made."""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
from dataclasses import fields

from nsbench.config.schema import (
    PRESENTATION_KEYS,
    Run,
    default_of,
    defaults,
    sections_of,
)


def _plain(value):
    return defaults(value) if dataclasses.is_dataclass(value) else value


def upgrade(cfg: dict) -> tuple[dict, list[str]]:
    """A config with renamed keys under their new names, and a one-line notice for each."""
    es = cfg.get("es") or {}
    if es.get("layerwise") is None:
        return cfg, []
    update = "one_layer" if es["layerwise"] else es.get("update", "full")
    note = f"es.layerwise={str(es['layerwise']).lower()} is now es.update={update} (the old name still works)"
    return {**cfg, "es": {**es, "layerwise": None, "update": update}}, [note]


def identity(cfg: dict) -> dict:
    """What a run computes: the config without presentation keys (nor Hydra's own node), keys
    added since the first release only where set away from their default, renamed keys as
    they were first named."""
    core = copy.deepcopy({k: v for k, v in upgrade(cfg)[0].items() if k not in PRESENTATION_KEYS and k != "hydra"})
    es = core.get("es")
    if isinstance(es, dict):  # es.update was es.layerwise (a bool)
        update = es.pop("update", "full")
        es.pop("layerwise", None)
        es["layerwise"] = update == "one_layer"
        if update == "authors":
            es["update"] = update
    for f in fields(Run):
        if f.metadata["added"] and f.name in core and core[f.name] == _plain(default_of(f)):
            del core[f.name]
    for name, section in sections_of(core).items():
        node = core.get(name)
        if section is None or not isinstance(node, dict):
            continue
        for f in fields(section):
            if f.name in node and (not f.metadata["identity"]
                                   or (f.metadata["added"] and node[f.name] == default_of(f))):
                del node[f.name]
    return core


def config_hash(cfg: dict) -> str:
    """Identity of a run, as a short hash (decides "already complete" and which checkpoint resumes)."""
    return hashlib.sha256(json.dumps(identity(cfg), sort_keys=True, default=str).encode()).hexdigest()[:16]


def complete(cfg: dict) -> dict:
    """Renamed keys under their new names, and keys added since a config was written at their
    defaults (run folders of older releases read like new ones)."""
    cfg = copy.deepcopy(upgrade(cfg)[0])
    for f in fields(Run):
        if f.metadata["added"] and f.name not in cfg:
            cfg[f.name] = _plain(default_of(f))
    for name, section in sections_of(cfg).items():
        node = cfg.get(name)
        if section is not None and isinstance(node, dict):
            for f in fields(section):
                if f.metadata["added"] and f.name not in node:
                    node[f.name] = default_of(f)
    return cfg
