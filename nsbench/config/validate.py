"""Validate a composed config before any work: one line naming key, value and what is allowed.

Walks the schema (every key's own check, unknown keys named), then the rules that tie keys
together.
"""

from __future__ import annotations

import dataclasses
import difflib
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
        close = difflib.get_close_matches(extra[0], names, n=3, cutoff=0.6)
        hint = f"; did you mean {' or '.join(prefix + c for c in close)}?" if close else ""
        fail(f"{prefix}{extra[0]}", node[extra[0]], f"not a key of {where}{hint}")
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
    _trackers(cfg.get("tracker"))
    horizon = cfg["env"]["max_episode_steps"]
    Int(2, horizon, allowed=f"must be an integer in [2, {horizon}] (env.max_episode_steps is {horizon})")(
        "behavior.length", cfg["behavior"]["length"])
    n = cfg["es"]["population"]
    if cfg["es"]["mirrored"] and n % 2:
        fail("es.population", n, "must be even with es.mirrored=true (mirrored pairs)")
    _options(complete(cfg))
    _novelty(cfg)


def _trackers(node) -> None:
    """tracker: none, or a mapping of sinks (tracker=[tensorboard,mlflow]), each its own keys."""
    if node is None:
        return
    if not isinstance(node, Mapping):
        fail("tracker", node, f"must be a list of trackers, e.g. tracker=[tensorboard,mlflow] (known: "
             f"{', '.join(schema.TRACKERS)})")
    for name, sink in node.items():
        if name not in schema.TRACKERS:
            fail("tracker", name, f"allowed are {', '.join(schema.TRACKERS)}")
        if not isinstance(sink, Mapping):
            fail(f"tracker.{name}", sink, f"must be a mapping of the {name} keys")
        _walk(sink, schema.TRACKERS[name], f"tracker.{name}.", f"the {name} tracker")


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
    if nov.get("buffer") == "online" and nov.get("archive_policy") == "first":
        fail("novelty.buffer", "online", "needs novelty.archive_policy=fifo (a first-kept buffer would freeze "
             "on the first generation)")
    default_size = schema.NOVELTY_KINDS[nov["kind"]].__dataclass_fields__["archive_size"].default if nov else None
    if nov.get("buffer") == "online" and nov.get("archive_size", default_size) != default_size:
        fail("novelty.archive_size", nov["archive_size"], "is unused with novelty.buffer=online (the buffer is one "
             f"generation, its members and centre): leave it at its default, {default_size}")
    if nov.get("lengths") == "episode" and cfg["behavior"]["sampling"] != "horizon":
        fail("novelty.lengths", "episode", "needs behavior.sampling=horizon (the authors' episode sampling pads "
             "at the front, not after the end: use novelty.lengths=fixed)")


def _novelty(cfg: Mapping) -> None:
    """A method is what its yaml composes (conf/method/, or a user's folder): a novelty kind, or
    none, and a pressure rule. A rule that weighs novelty needs a scorer; one without is reward only."""
    name = cfg["method"]["name"]
    nov = cfg.get("novelty")
    pressure = cfg.get("pressure") or {}
    weighs_novelty = pressure.get("initial", 1.0) < 1.0 or bool(pressure.get("adapt"))
    if nov is None:
        if weighs_novelty:
            fail("novelty", None, f"method {name}'s pressure weighs novelty (pressure.initial="
                 f"{pressure.get('initial')}, adapt={pressure.get('adapt')}): its yaml needs a novelty kind, "
                 f"one of {', '.join(schema.NOVELTY_KINDS)} (- /novelty: KIND in its defaults)")
        return
    if not weighs_novelty:
        fail("novelty", "set", f"method {name}'s pressure never weighs novelty (w = 1 throughout): drop the "
             "novelty from its yaml, or give it pressure novelty or adaptive")
    kind = nov.get("kind") if isinstance(nov, Mapping) else nov
    if kind not in schema.NOVELTY_KINDS:
        fail("novelty.kind", kind, f"allowed are {', '.join(schema.NOVELTY_KINDS)}")
    own = {f.name for f in dataclasses.fields(schema.NOVELTY_KINDS[kind])}
    for other, section in schema.NOVELTY_KINDS.items():
        theirs = {f.name for f in dataclasses.fields(section)} - own
        if other != kind and set(nov) & theirs and not own <= set(nov):  # another kind's block, relabelled
            fail("novelty.kind", kind, f"the block holds {other} keys ({', '.join(sorted(set(nov) & theirs))}): "
                 f"the kind comes with the method's yaml (- /novelty: {kind})")
    _walk(nov, schema.NOVELTY_KINDS[kind], "novelty.", f"{kind} novelty (method {name})")
    if kind == "knn":
        k = nov["k"]
        Int(k, allowed=f"must be an integer >= novelty.k={k}")("novelty.archive_size", nov["archive_size"])


def check_seeds(config) -> None:
    """Every seed= of the grid checked as a run checks `seed` (config/schema.py): a sweep's cost is
    composed once per group of points, without its seed (the one key that differs within a group)."""
    import dataclasses

    from nsbench.config.sweep_grid import grid_points

    check = next(f for f in dataclasses.fields(schema.Run) if f.name == "seed").metadata["check"]
    for value in sorted({o.split("=", 1)[1] for point in grid_points(config) for o in point if o.startswith("seed=")}):
        check("seed", int(value) if value.lstrip("-").isdigit() else value)
