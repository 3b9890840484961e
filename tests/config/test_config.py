"""The schema and validate(): every key checked with one line, run identities stable, Hydra's
composition taken from the schema."""

import dataclasses
import math
import re

import pytest

from nsbench.config import ConfigError, config_hash, schema, validate
from tests.helpers import ROOT, smoke_config

# Config hashes of runs made before the schema existed: a run's identity must never move, or
# finished sweeps would be recomputed (and resumed runs would not find their checkpoints).
GOLDEN_HASHES = {
    "env=inverted_pendulum method=nsr_ae budget=quick": "cbe8d5bf4f4c811b",
    "env=hopper method=es budget=paper": "05a9a58409379102",
    "env=half_cheetah method=ns_knn budget=smoke": "079f10e63a68025b",
    "env=inverted_double_pendulum method=ns_ae budget=quick": "763fc0f4654dd43f",
    "env=hopper method=nsr_knn budget=quick": "db01bf7da91acb28",
}


@pytest.mark.parametrize("overrides", sorted(GOLDEN_HASHES))
def test_run_identities_are_unchanged(overrides):
    from nsbench.config.store import compose_config

    for rerun in ("off", "save"):  # presentation: never part of the identity
        assert config_hash(compose_config(overrides.split() + [f"rerun={rerun}"])) == GOLDEN_HASHES[overrides]


def test_presentation_keys_are_left_out_of_identity_and_folder_names():
    from nsbench.config.store import OVERRIDE_DIRNAME_EXCLUDES

    cfg = smoke_config()
    changed = {**cfg, "quiet": not cfg["quiet"], "workers": 7, "progress_every": 3, "checkpoint_every": 0,
               "plot": False, "rerun": {**cfg["rerun"], "mode": "save", "bodies": 0}, "save_behaviors": True,
               "kernels": "native",
               "tracker": smoke_config(tracker="[tensorboard,mlflow]")["tracker"]}
    assert config_hash(changed) == config_hash(cfg)
    assert config_hash({**cfg, "seed": 1}) != config_hash(cfg)
    assert set(schema.PRESENTATION_KEYS) == {"quiet", "plot", "progress_every", "workers", "checkpoint_every", "rerun",
                                             "save_behaviors", "tracker", "kernels"}
    assert set(schema.PRESENTATION_KEYS) <= set(OVERRIDE_DIRNAME_EXCLUDES)


def test_every_schema_key_has_a_meaning_and_a_check():
    for section in [schema.Run, *schema.SECTIONS.values(), *schema.NOVELTY_KINDS.values(), *schema.TRACKERS.values()]:
        for f in dataclasses.fields(section):
            assert f.metadata["meaning"], (section.__name__, f.name)
            is_section = f.name in schema.SECTIONS or f.name in ("novelty", "tracker")
            assert (f.metadata["check"] is None) == is_section, (section.__name__, f.name)


def test_the_methods_compose_their_novelty_and_pressure_from_the_schema():
    from nsbench.config.store import method_options

    kinds = method_options()
    assert kinds == {"es": None, "ns_knn": "knn", "nsr_knn": "knn", "ns_ae": "ae", "nsr_ae": "ae",
                     "ns_seq_ae": "seq_ae", "nsr_seq_ae": "seq_ae"}
    for method, kind in kinds.items():
        cfg = smoke_config(method=method)
        if kind is None:
            assert cfg["novelty"] is None
        else:
            assert cfg["novelty"] == schema.defaults(schema.NOVELTY_KINDS[kind])
        rule = "reward" if method == "es" else "novelty" if method.startswith("ns_") else "adaptive"
        assert cfg["pressure"] == schema.defaults(schema.PRESSURE_RULES[rule])
    assert smoke_config(rerun="serve")["rerun"] == schema.defaults(schema.Rerun(mode="serve"))


def test_an_unknown_key_is_named_with_the_keys_it_may_have_meant():
    with pytest.raises(ConfigError, match=r"^es\.sigmaa=0\.2: not a key of es; did you mean es\.sigma\?$"):
        validate({**smoke_config(), "es": {**smoke_config()["es"], "sigmaa": 0.2}})
    with pytest.raises(ConfigError, match=r"^colour='red': not a key of the config"):
        validate({**smoke_config(), "colour": "red"})


@pytest.mark.parametrize("sweep", sorted(p.stem for p in (ROOT / "sweeps").glob("*.yaml")))
@pytest.mark.parametrize("budget", ["smoke", "quick", "paper"])
def test_every_sweep_composes(sweep, budget):
    from hydra import compose, initialize_config_dir

    import nsbench.config.store  # noqa: F401  (registers the schema's groups)

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"+sweep={sweep}", f"budget={budget}"], return_hydra_config=True)
    params = cfg.hydra.sweeper.params
    assert "seed" in params and params["seed"]
    assert str(cfg.hydra.sweep.dir).endswith(f"{sweep}/{budget}")


def test_the_methods_sweep_adds_the_task_the_paper_left_out_and_the_grid_sweeps_do_not():
    from nsbench.config.compose import expected_points

    def tasks(sweep, budget, *over):
        return sorted({p.split(",")[0] for p in expected_points(sweep, budget, list(over))})

    paper_four = ["env=half_cheetah", "env=hopper", "env=inverted_double_pendulum", "env=inverted_pendulum"]
    assert tasks("methods", "quick") == sorted(paper_four + ["env=walker2d"])
    assert tasks("sparsity", "quick") == paper_four
    assert tasks("methods", "long") == ["env=half_cheetah", "env=hopper"]
    # the paper's tasks chosen on the command line: the extra task is still added, once
    assert tasks("methods", "quick", "budget.sweep_envs='hopper,walker2d'") == ["env=hopper", "env=walker2d"]
    assert tasks("methods", "quick", "budget.extra_envs=") == paper_four


def test_paper_budget_uses_per_task_generations():
    assert smoke_config(budget="paper", env="hopper")["generations"] == 3000
    assert smoke_config(budget="paper", env="half_cheetah")["generations"] == 2000
    assert smoke_config(budget="paper", env="walker2d")["generations"] == 2000  # the authors' Walker2d max_iter


def test_workers_default_to_every_cpu_the_run_may_use():
    import os

    from nsbench.run.build import resolve_workers
    assert smoke_config()["workers"] == "auto"
    assert resolve_workers(smoke_config(budget="quick")) == len(os.sched_getaffinity(0))
    assert resolve_workers(smoke_config()) == 1  # 7 members x 200 steps: workers would not pay for their start-up
    assert resolve_workers(smoke_config(workers=3)) == 3
    assert smoke_config(launcher="local")["workers"] == 1  # one job per core: one worker each


# Every validated key, with one bad value each: checked in-process against validate() (fast),
# the CLI cases above check the exit code and the message end to end.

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


def test_variant_authors_switches_every_option_and_the_per_task_settings():
    from nsbench.config.store import compose_config

    ip = compose_config(["variant=authors", "env=inverted_pendulum", "method=nsr_knn"])
    assert ip["variant"]["name"] == "authors"
    assert (ip["es"]["update"], ip["es"]["ranks"]) == ("authors", "authors")
    assert (ip["policy"]["stochastic"], ip["policy"]["centre_action"]) == (True, "sample")
    assert (ip["behavior"]["characteristic"], ip["behavior"]["sampling"]) == ("authors", "episode")
    assert (ip["env"]["max_episode_steps"], ip["env"]["early_stop_return"]) == (5000, 5000)
    assert ip["novelty"]["sequential"] and ip["novelty"]["zero_until_k"]
    ae = compose_config(["variant=authors", "env=inverted_double_pendulum", "method=ns_ae"])["novelty"]
    assert {k: ae[k] for k in ("mask", "archive_policy", "loss", "batch_order", "reset_per_pass")} == \
        {"mask": "authors", "archive_policy": "first", "loss": "mse", "batch_order": "fixed", "reset_per_pass": True}
    idp = compose_config(["variant=authors", "env=inverted_double_pendulum"])["es"]
    assert (idp["population"], idp["lr"], idp["sigma"]) == (100, 0.001, 0.01)
    validate(ip)
    paper = compose_config(["env=inverted_pendulum", "method=nsr_knn"])
    assert config_hash(ip) != config_hash(paper)
    for key, value in (("es.update", "full"), ("policy.centre_action", "mean"), ("novelty.sequential", False)):
        section, name = key.split(".")
        assert paper[section][name] == value  # every option defaults to the paper's text


def test_an_option_set_to_its_default_or_absent_leaves_the_identity_alone():
    cfg = smoke_config(method="ns_knn")
    older = {**cfg, "es": {k: v for k, v in cfg["es"].items() if k not in ("update", "ranks", "layerwise")},
             "novelty": {k: v for k, v in cfg["novelty"].items() if k not in ("sequential", "zero_until_k")}}
    older.pop("variant")
    assert config_hash(older) == config_hash(cfg)  # a run folder written before the options existed
    validate(older)
    renamed = {**cfg, "es": {**cfg["es"], "layerwise": True}}
    one_layer = {**cfg, "es": {**cfg["es"], "update": "one_layer"}}
    assert config_hash(renamed) == config_hash(one_layer) != config_hash(cfg)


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


def test_the_authors_preset_composes_each_tasks_policy_as_their_runs_had_it():
    """analysis/reference/settings.csv: what the authors' trainer read (stochastic_effective) in
    every main run of a task; InvertedDoublePendulum's runs were deterministic."""
    import pandas as pd

    from nsbench.config.store import compose_config
    from tests.helpers import ROOT

    settings = pd.read_csv(ROOT / "analysis" / "reference" / "settings.csv")
    assert set(settings["env"]) == {"inverted_pendulum", "inverted_double_pendulum", "half_cheetah", "hopper", "walker2d"}
    for row in settings.itertuples():
        cfg = compose_config(["variant=authors", f"env={row.env}"])
        assert cfg["policy"]["stochastic"] == row.stochastic, row.env
        assert cfg["policy"]["centre_action"] == ("sample" if row.stochastic else "mean"), row.env
        assert cfg["es"]["centre_eval"] == "after_update"
        assert compose_config([f"env={row.env}"])["es"]["centre_eval"] == "with_population"
