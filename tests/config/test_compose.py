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


def _both(overrides_list, searched=()):
    """Each overrides' plain config from compose_in_app and from one GroupedComposer (which sees
    them all, so its bases are reused), or the error each raised."""
    from nsbench.config.compose import GroupedComposer, compose_in_app

    grouped = GroupedComposer()

    def outcome(compose, overrides):
        try:
            return compose([*searched, *overrides])
        except Exception as exc:  # noqa: BLE001 -- the same failure is part of the same result
            return type(exc).__name__, str(exc)
    return [outcome(compose_in_app, o) for o in overrides_list], [outcome(grouped, o) for o in overrides_list]


@pytest.mark.parametrize("sweep", sorted(p.stem for p in (ROOT / "sweeps").glob("*.yaml")))
def test_the_grouped_composer_gives_every_sweeps_points_exactly_what_hydra_composes(sweep):
    """A plan, a sweep's ETA and the relaunch check compose each point through GroupedComposer:
    it must give what Hydra gives, on points that share their groups and differ in values."""
    from hydra import compose, initialize_config_dir

    import nsbench.config.store  # noqa: F401  (registers the schema's groups)
    from nsbench.config.compose import GroupedComposer, compose_in_app, hydra_config
    from nsbench.config.sweep_grid import grid_points

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        config = compose(config_name="config", overrides=[f"+sweep={sweep}", "budget=quick"], return_hydra_config=True)
        points = [list(p) for p in grid_points(config)][:40]  # a sweep's first groups, all their seeds
        with hydra_config(config):
            grouped = GroupedComposer()
            every = [grouped(p) for p in points]  # all of them, through one composer: its bases reused
            step = max(1, len(points) // 5)
            for i in range(0, len(points), step):
                assert every[i] == compose_in_app(points[i]), points[i]
            assert len(grouped._bases) < len(points)  # shared: else nothing was saved


def test_the_grouped_composer_treats_each_kind_of_override_as_hydra_does(tmp_path):
    from hydra import initialize_config_dir

    import nsbench.config.store  # noqa: F401  (registers the schema's groups)

    (tmp_path / "method").mkdir()
    (tmp_path / "method" / "ns_half.yaml").write_text(
        "# @package _global_\ndefaults:\n  - /novelty: knn\n  - /pressure: novelty\n"
        "method:\n  name: ns_half\npressure:\n  initial: 0.5\n")
    (tmp_path / "extra").mkdir()
    (tmp_path / "extra" / "wide.yaml").write_text("width: 3\n")
    cases = [
        ["env=hopper", "novelty.sparsity=0.5", "novelty.hidden=[100,50]"],
        ["env=hopper", "novelty.sparsity=0.25"],
        ["novelty.sparsity=0.5", "env=hopper", "novelty.sparsity=0.1"],   # the last value wins
        ["method=ns_knn", "novelty.k=5"],
        ["env={max_episode_steps: 7}"],                                   # a dict on a group: a value
        ["+extra_key=1"], ["++seed=4"], ["~novelty.sparsity"],
        ["method=ns_half", "novelty.k=3"],                                # a group only the searchpath has
        ["+extra=wide"],                                                  # ditto, a new group
        ["novelty.sparsityy=0.5"], ["+seed=2"], ["env=no_such_task"], ["~tracker"],  # errors: the same
        ["novelty.sparsityy=0.5", "foo@bar=1"],                           # ditto, the first one named
    ]
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        hydra, grouped = _both(cases, searched=[f"hydra.searchpath=[file://{tmp_path}]"])
    for case, h, g in zip(cases, hydra, grouped):
        assert g == h, case
    assert hydra[0]["novelty"]["sparsity"] == 0.5 and hydra[2]["novelty"]["sparsity"] == 0.1
    assert hydra[8]["pressure"]["initial"] == 0.5 and hydra[9]["extra"] == {"width": 3}
    assert all(isinstance(h, tuple) for h in hydra[-5:]), hydra[-5:]
    assert not [(c, h) for c, h in zip(cases[:-5], hydra[:-5]) if isinstance(h, tuple)]
