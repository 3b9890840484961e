"""Composing as a launch does: every sweep and budget, the paper budget's per-task generations, the
authors' variant and preset."""

import pytest

from nsbench.config import config_hash, validate
from tests.helpers import ROOT, smoke_config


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
