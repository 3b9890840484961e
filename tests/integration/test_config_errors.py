"""Bad input: one line naming key, value and what is allowed; exit 2; no complete-looking run."""

import pytest

from tests.conftest import run_cli

CASES = [
    (["novelty.sparsity=1.5"], "novelty.sparsity=1.5"),
    (["novelty.sparsity=0"], "novelty.sparsity=0"),
    (["method=ns_knn", "novelty.archive_size=5"], "novelty.archive_size=5"),
    (["behavior.length=1"], "behavior.length=1"),
    (["behavior.length=201"], "behavior.length=201"),  # smoke episodes are 200 steps
    (["es.population=1"], "es.population=1"),
    (["es.population=7"], "es.population=7"),
    (["es.sigma=0"], "es.sigma=0"),
    (["es.sigma=-0.1"], "es.sigma=-0.1"),
    (["generations=-3"], "generations=-3"),
    (["generations=0"], "generations=0"),
    (["env.gym_id=NoSuchEnv-v0"], "env.gym_id='NoSuchEnv-v0'"),
    (["es.optimizer=rmsprop"], "es.optimizer='rmsprop'"),
    (["novelty.hidden=[]"], "novelty.hidden=[]"),
    (["pressure.initial=1.5"], "pressure.initial=1.5"),
]


@pytest.mark.parametrize("overrides,needle", CASES, ids=[c[1] for c in CASES])
def test_invalid_value_fails_before_any_work(tmp_path, overrides, needle):
    d = tmp_path / "run"
    proc = run_cli("budget=smoke", "rerun=off", *overrides, f"hydra.run.dir={d}", check=False)
    assert proc.returncode == 2, proc.stderr
    lines = [ln for ln in proc.stderr.splitlines() if ln.startswith("nsbench: error:")]
    assert len(lines) == 1 and needle in lines[0], proc.stderr
    assert not (d / "run.json").exists() and not (d / "metrics.csv").exists()


@pytest.mark.parametrize("group,bad,valid", [("env", "pong", "hopper"), ("method", "ppo", "nsr_knn")])
def test_unknown_group_option_lists_valid_ones(tmp_path, group, bad, valid):
    proc = run_cli(f"{group}={bad}", "budget=smoke", f"hydra.run.dir={tmp_path / 'r'}", check=False)
    assert proc.returncode == 2
    assert bad in proc.stderr and valid in proc.stderr


def test_knn_method_given_ae_key_is_rejected(tmp_path):
    proc = run_cli("method=ns_knn", "novelty.sparsity=0.5", "budget=smoke", f"hydra.run.dir={tmp_path / 'r'}",
                   check=False)
    assert proc.returncode == 2 and "novelty.sparsity" in proc.stderr


# Every validated key, with one bad value each: checked in-process against validate() (fast),
# the CLI cases above check the exit code and the message end to end.
from tests.conftest import smoke_config  # noqa: E402

EVERY_KEY = [
    ("seed", -1), ("generations", 0), ("progress_every", 0), ("workers", 0), ("workers", "all"),
    ("checkpoint_every", -1),
    ("quiet", "yes"), ("plot", 3), ("backend", "jax"), ("env.gym_id", "Nope-v0"), ("env.bc", "nope"),
    ("env.trace", "nope"), ("env.max_episode_steps", 0), ("behavior.length", 1), ("policy.hidden", []),
    ("policy.stochastic", "no"), ("es.mirrored", 1), ("es.population", 1), ("es.sigma", 0.0), ("es.lr", -1.0),
    ("es.optimizer", "sgdm"), ("es.weight_decay", -0.1), ("es.obs_norm", None), ("es.layerwise", "x"),
    ("method.name", "ppo"), ("pressure.initial", 2.0), ("pressure.adapt", "x"), ("pressure.delta", -0.5),
    ("pressure.patience", 0), ("rerun.mode", "stream"), ("rerun.every", 0), ("rerun.max_paths", -1),
    ("rerun.archive_points", -1),
]
AE_KEYS = [("novelty.hidden", [0]), ("novelty.sparsity", 1.01), ("novelty.archive_size", 0),
           ("novelty.batch_size", 0), ("novelty.lr", 0.0), ("novelty.steps_per_generation", 0),
           ("novelty.epochs_per_generation", 0), ("novelty.reset_optimizer", "x"), ("novelty.kind", "knn"),
           ("novelty.k", 10)]
KNN_KEYS = [("novelty.k", 0), ("novelty.archive_size", 9), ("novelty.metric", "cosine"), ("novelty.sparsity", 0.5)]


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
    from nsbench.config import ConfigError, validate

    cfg = smoke_config(method=method)
    validate(cfg)  # the unmodified config is valid
    _set(cfg, key, value)
    with pytest.raises(ConfigError) as err:
        validate(cfg)
    assert str(err.value).startswith(f"{key}=") and "\n" not in str(err.value)
