"""Validate a composed config before any work: one line naming key, value and what is allowed."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import gymnasium as gym

from nsbench.envs.behaviors import BC_FUNCTIONS, TRACE_FUNCTIONS

METHOD_NOVELTY = {"es": None, "ns_knn": "knn", "nsr_knn": "knn", "ns_ae": "ae", "nsr_ae": "ae"}
RERUN_MODES = ("off", "save", "spawn", "connect", "serve")
KNN_KEYS = {"kind", "k", "archive_size", "metric"}
AE_KEYS = {"kind", "hidden", "sparsity", "archive_size", "batch_size", "lr", "steps_per_generation",
           "epochs_per_generation", "reset_optimizer"}


class ConfigError(ValueError):
    """A bad config value; str() is the one line shown to the user."""


def _get(cfg, dotted):
    node = cfg
    for part in dotted.split("."):
        node = node[part]
    return node


def _fail(key, value, allowed):
    raise ConfigError(f"{key}={value!r}: {allowed}")


def _int(cfg, key, lo=None, hi=None, allowed=None):
    v = _get(cfg, key)
    if isinstance(v, bool) or not isinstance(v, int):
        _fail(key, v, allowed or "must be an integer")
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        rng = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"
        _fail(key, v, allowed or f"must be an integer {rng}")
    return v


def _num(cfg, key, lo=None, hi=None, lo_open=False, allowed=None):
    v = _get(cfg, key)
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        _fail(key, v, allowed or "must be a number")
    bad_lo = lo is not None and (v <= lo if lo_open else v < lo)
    bad_hi = hi is not None and v > hi
    if bad_lo or bad_hi or v != v:
        left = "(" if lo_open else "["
        _fail(key, v, allowed or (f"must be in {left}{lo}, {hi}]" if hi is not None else
                                  f"must be {'>' if lo_open else '>='} {lo}"))
    return v


def _bool(cfg, key):
    v = _get(cfg, key)
    if not isinstance(v, bool):
        _fail(key, v, "must be true or false")
    return v


def _choice(cfg, key, choices):
    v = _get(cfg, key)
    if v not in choices:
        _fail(key, v, f"allowed are {', '.join(map(str, choices))}")
    return v


def _layers(cfg, key):
    v = _get(cfg, key)
    if isinstance(v, (str, bytes)) or not isinstance(v, Sequence) or len(v) == 0 or not all(
            isinstance(h, int) and not isinstance(h, bool) and h >= 1 for h in v):
        _fail(key, v if not isinstance(v, Sequence) or isinstance(v, str) else list(v),
              "must be a non-empty list of positive integers, e.g. [100] or [100,50]")


def validate(cfg: Mapping) -> None:
    """Raise ConfigError on the first bad value. `cfg` is the composed config (resolved)."""
    _int(cfg, "seed", 0)
    _int(cfg, "generations", 1, allowed="must be an integer >= 1 (the number of generations to run)")
    _int(cfg, "progress_every", 1)
    if _get(cfg, "workers") != "auto":
        _int(cfg, "workers", 1, allowed="must be auto (every CPU this process may use) or an integer >= 1")
    _int(cfg, "checkpoint_every", 0)
    _bool(cfg, "quiet")
    _bool(cfg, "plot")
    _choice(cfg, "backend", ("auto", "mujoco", "gym"))

    # env
    gym_id = _get(cfg, "env.gym_id")
    if gym_id not in gym.registry:
        _fail("env.gym_id", gym_id, "not a registered gymnasium id (e.g. Hopper-v5, HalfCheetah-v5)")
    _choice(cfg, "env.bc", sorted(BC_FUNCTIONS))
    if _get(cfg, "env.trace") is not None:
        _choice(cfg, "env.trace", sorted(TRACE_FUNCTIONS))
    horizon = _int(cfg, "env.max_episode_steps", 1)
    _int(cfg, "behavior.length", 2, horizon,
         allowed=f"must be an integer in [2, {horizon}] (env.max_episode_steps is {horizon})")

    # policy and ES
    _layers(cfg, "policy.hidden")
    _bool(cfg, "policy.stochastic")
    mirrored = _bool(cfg, "es.mirrored")
    n = _int(cfg, "es.population", 2)
    if mirrored and n % 2:
        _fail("es.population", n, "must be even with es.mirrored=true (mirrored pairs)")
    _num(cfg, "es.sigma", 0, lo_open=True)
    _num(cfg, "es.lr", 0, lo_open=True)
    _choice(cfg, "es.optimizer", ("sgd", "adam"))
    _num(cfg, "es.weight_decay", 0)
    _bool(cfg, "es.obs_norm")
    _bool(cfg, "es.layerwise")

    # method, novelty, pressure
    name = _choice(cfg, "method.name", sorted(METHOD_NOVELTY))
    kind = METHOD_NOVELTY[name]
    nov = cfg.get("novelty")
    if kind is None:
        if nov is not None:
            _fail("novelty", "set", f"method {name} uses no novelty; drop the novelty keys")
    else:
        if nov is None:
            _fail("novelty", None, f"method {name} needs novelty.kind={kind}")
        _choice(cfg, "novelty.kind", (kind,))
        extra = set(nov) - (KNN_KEYS if kind == "knn" else AE_KEYS)
        if extra:
            key = sorted(extra)[0]
            _fail(f"novelty.{key}", nov[key], f"not a key of {kind} novelty (method {name})")
        if kind == "knn":
            k = _int(cfg, "novelty.k", 1)
            _int(cfg, "novelty.archive_size", k, allowed=f"must be an integer >= novelty.k={k}")
            _choice(cfg, "novelty.metric", ("euclidean", "sqeuclidean"))
        else:
            _layers(cfg, "novelty.hidden")
            _num(cfg, "novelty.sparsity", 0, 1, lo_open=True)
            _int(cfg, "novelty.archive_size", 1)
            _int(cfg, "novelty.batch_size", 1)
            _num(cfg, "novelty.lr", 0, lo_open=True)
            _int(cfg, "novelty.steps_per_generation", 1)
            if _get(cfg, "novelty.epochs_per_generation") is not None:
                _int(cfg, "novelty.epochs_per_generation", 1)
            _bool(cfg, "novelty.reset_optimizer")
    _num(cfg, "pressure.initial", 0, 1)
    _bool(cfg, "pressure.adapt")
    _num(cfg, "pressure.delta", 0, 1)
    _int(cfg, "pressure.patience", 1)

    # rerun
    _choice(cfg, "rerun.mode", RERUN_MODES)
    _int(cfg, "rerun.every", 1)
    _int(cfg, "rerun.max_paths", 0)
    _int(cfg, "rerun.archive_points", 0)
