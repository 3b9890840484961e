"""validate(): every key checked with one line naming the bad value and what is allowed, before any
work."""

import math
import re

import pytest

from nsbench.config import ConfigError, validate
from tests.helpers import smoke_config


def test_an_unknown_key_is_named_with_the_keys_it_may_have_meant():
    with pytest.raises(ConfigError, match=r"^es\.sigmaa=0\.2: not a key of es; did you mean es\.sigma\?$"):
        validate({**smoke_config(), "es": {**smoke_config()["es"], "sigmaa": 0.2}})
    with pytest.raises(ConfigError, match=r"^colour='red': not a key of the config"):
        validate({**smoke_config(), "colour": "red"})


# Every validated key, with one bad value each: checked in-process against validate() (fast);
# the CLI's cases (tests/integration/test_config_errors.py) check the exit code and the message end to end.
EVERY_KEY = [
    ("seed", -1), ("generations", 0), ("progress_every", 0), ("workers", 0), ("workers", "all"),
    ("checkpoint_every", -1),
    ("quiet", "yes"), ("plot", 3), ("backend", "jax"), ("env.gym_id", "Nope-v0"), ("env.bc", "nope"),
    ("env.trace", "nope"), ("env.max_episode_steps", 0), ("behavior.length", 1), ("policy.hidden", []),
    ("policy.stochastic", "no"), ("es.mirrored", 1), ("es.population", 1), ("es.sigma", 0.0), ("es.lr", -1.0),
    ("es.optimizer", "sgdm"), ("es.weight_decay", -0.1), ("es.obs_norm", None), ("es.layerwise", "x"),
    ("method.name", 3), ("pressure.initial", 2.0), ("pressure.adapt", "x"), ("pressure.delta", -0.5),
    ("pressure.patience", 0), ("rerun.mode", "stream"), ("rerun.every", 0), ("rerun.max_paths", -1),
    ("rerun.archive_points", -1), ("rerun.web_port", 0), ("rerun.bind", 5), ("env.kwargs", "x"),
    ("env.paper_generations", 0), ("budget.name", 3), ("es.update", "layer"), ("es.ranks", "dense"),
    ("policy.centre_action", "best"), ("behavior.characteristic", "mine"), ("behavior.sampling", "all"),
    ("env.early_stop_return", "x"), ("variant.name", "mine"), ("budget.sweeps", "methods,sparsiy"),
    ("budget.sweeps", ""), ("budget.sweeps", ["methods"]),
]


AE_KEYS = [("novelty.hidden", [0]), ("novelty.sparsity", 1.01), ("novelty.archive_size", 0),
           ("novelty.batch_size", 0), ("novelty.lr", 0.0), ("novelty.steps_per_generation", 0),
           ("novelty.epochs_per_generation", 0), ("novelty.reset_optimizer", "x"), ("novelty.kind", "knn"),
           ("novelty.k", 10), ("novelty.mask", "largest"), ("novelty.archive_policy", "lifo"), ("novelty.loss", "l1"),
           ("novelty.batch_order", "sorted"), ("novelty.reset_per_pass", 1)]


KNN_KEYS = [("novelty.k", 0), ("novelty.archive_size", 9), ("novelty.metric", "cosine"), ("novelty.sparsity", 0.5),
            ("novelty.sequential", "yes"), ("novelty.zero_until_k", 0)]


def _set(cfg, dotted, value):
    node = cfg
    *parents, last = dotted.split(".")
    for p in parents:
        node = node[p]
    node[last] = value


@pytest.mark.parametrize("method,key,value", [("nsr_ae", k, v) for k, v in EVERY_KEY + AE_KEYS]
                         + [("ns_knn", k, v) for k, v in KNN_KEYS] + [("es", "novelty", {"kind": "knn"})],
                         ids=lambda x: str(x))
def test_every_key_is_validated_and_named(method, key, value):
    cfg = smoke_config(method=method)
    validate(cfg)  # the unmodified config is valid
    _set(cfg, key, value)
    with pytest.raises(ConfigError) as err:
        validate(cfg)
    assert str(err.value).startswith(f"{key}=") and "\n" not in str(err.value)


@pytest.mark.parametrize("key,value", [("es.sigma", math.inf), ("es.lr", math.nan), ("pressure.initial", -math.inf),
                                       ("env.early_stop_return", math.inf), ("novelty.sparsity", math.nan),
                                       ("es.weight_decay", math.inf)], ids=str)
def test_a_non_finite_number_is_refused_before_any_work(key, value):
    """es.sigma=inf once ran to 'complete' with every member non-finite."""
    cfg = smoke_config(method="nsr_ae")
    _set(cfg, key, value)
    with pytest.raises(ConfigError, match=rf"^{re.escape(key)}={value!r}: must be a finite number"):
        validate(cfg)


@pytest.mark.parametrize("method,key,value,needle", [
    ("ns_ae", "policy.centre_action", "sample", "needs policy.stochastic=true"),
    ("ns_ae", "novelty.batch_order", "fixed", "needs novelty.epochs_per_generation"),
    ("ns_seq_ae", "behavior.sampling", "episode", "^novelty.lengths='episode': needs behavior.sampling=horizon"),
])
def test_options_that_need_another_key_say_which(method, key, value, needle):
    cfg = smoke_config(method=method)
    _set(cfg, key, value)
    with pytest.raises(ConfigError, match=needle):
        validate(cfg)


@pytest.mark.parametrize("method,key,value,needle", [
    ("ns_ae", "novelty.archive_policy", "first", "^novelty.buffer='online': needs novelty.archive_policy=fifo"),
    ("ns_ae", "novelty.archive_size", 500, "^novelty.archive_size=500: is unused with novelty.buffer=online"),
    ("nsr_seq_ae", "novelty.archive_size", 500, "^novelty.archive_size=500: is unused with novelty.buffer=online"),
])
def test_an_online_buffer_refuses_the_options_it_would_ignore_or_freeze(method, key, value, needle):
    cfg = smoke_config(method=method, **{"novelty.buffer": "online"})
    validate(cfg)  # online alone is fine
    _set(cfg, key, value)
    with pytest.raises(ConfigError, match=needle):
        validate(cfg)
