"""hydra/sweeper=nsbench_optuna (make tune): the same trials for every method, a study that a
relaunch continues without repeating or losing a trial, and bad input refused before any run."""

import optuna
import pytest

from hydra_plugins.nsbench_optuna_sweeper import optuna_sweeper as tuner
from tests.helpers import run_cli

ARGS = ["+tune=es", "env=inverted_pendulum", "budget=smoke", "rerun=off", "quiet=true"]


def _trials(sweep_dir):
    study = optuna.load_study(study_name="tune", storage=f"sqlite:///{sweep_dir / tuner.STUDY_FILE}")
    return study.get_trials(deepcopy=False)


def _runs(sweep_dir):
    return sorted(p.parent.name for p in sweep_dir.glob("*/run.json"))


def test_a_relaunch_continues_the_study_and_proposes_what_an_unbroken_one_would(tmp_path):
    whole, pieces = tmp_path / "whole", tmp_path / "pieces"
    run_cli(*ARGS, "hydra.sweeper.trials=4", f"hydra.sweep.dir={whole}")
    run_cli(*ARGS, "hydra.sweeper.trials=2", f"hydra.sweep.dir={pieces}")
    again = run_cli(*ARGS, "hydra.sweeper.trials=4", f"hydra.sweep.dir={pieces}")
    assert "tune: 4/4 trials" in again.stdout + again.stderr
    a, b = _trials(whole), _trials(pieces)
    assert [t.params for t in a] == [t.params for t in b] and len(b) == 4  # none repeated, none lost
    assert all(t.state == optuna.trial.TrialState.COMPLETE for t in b)
    assert [t.value for t in a] == [t.value for t in b]
    assert _runs(whole) == _runs(pieces) and len(_runs(pieces)) == 4
    assert all("es.lr=" in name and "tune" not in name for name in _runs(pieces))
    run_json = (pieces / _runs(pieces)[0] / ".hydra" / "config.yaml").read_text()
    assert "seed: 1000" in run_json  # the tuning seed, which no evaluation uses


def test_a_trial_left_running_by_a_crash_is_asked_again_with_its_parameters(tmp_path):
    study = tuner.open_study(tmp_path, seed=0)
    study.enqueue_trial({"es.lr": 0.01, "es.sigma": 0.1})
    left = study.ask()
    left.suggest_float("es.lr", 0.002, 0.05, log=True)
    left.suggest_float("es.sigma", 0.02, 0.5, log=True)  # a crash: never told
    run_cli(*ARGS, "hydra.sweeper.trials=1", f"hydra.sweep.dir={tmp_path}")
    states = [(t.state, t.params) for t in _trials(tmp_path)]
    assert states == [(optuna.trial.TrialState.FAIL, {"es.lr": 0.01, "es.sigma": 0.1}),
                      (optuna.trial.TrialState.COMPLETE, {"es.lr": 0.01, "es.sigma": 0.1})]
    assert _runs(tmp_path) == ["env=inverted_pendulum,es.lr=0.01,es.sigma=0.1"]


def test_a_swept_key_is_refused_in_one_line_before_any_run(tmp_path):
    out = run_cli(*ARGS, "env=inverted_pendulum,hopper", f"hydra.sweep.dir={tmp_path / 's'}", check=False)
    assert out.returncode == 2 and not (tmp_path / "s").exists()
    assert out.stderr.strip().splitlines()[-1] == ("nsbench: error: env=inverted_pendulum,hopper: the tuning sweeper "
                                                   "takes one value per key; the keys it tunes are hydra.sweeper.space's")


@pytest.mark.parametrize("space, message", [
    ({}, "hydra.sweeper.space is empty"),
    ({"es.lr": {"type": "uniform", "low": 0, "high": 1}}, "hydra.sweeper.space.es.lr.type='uniform': allowed are "
                                                          "float, int, categorical"),
    ({"es.lr": {"type": "float", "low": 0.1, "high": 0.1}}, "hydra.sweeper.space.es.lr: low=0.1, high=0.1"),
    ({"es.lr": {"type": "float", "low": 0.0, "high": 0.1, "log": True}},
     "hydra.sweeper.space.es.lr.low=0.0: a log-scaled key needs low > 0"),
    ({"novelty.hidden": {"type": "categorical", "choices": []}},
     "hydra.sweeper.space.novelty.hidden.choices: a categorical key needs a non-empty list"),
])
def test_every_bad_search_space_is_named(space, message):
    with pytest.raises(ValueError, match="^" + message.replace("[", r"\[").replace(".", r"\.")):
        tuner.check_space(space)


def test_every_method_is_tuned_with_the_same_trials_over_its_own_keys():
    from hydra import compose, initialize_config_dir

    import nsbench.cli  # noqa: F401  (registers the sweeper)
    from tests.helpers import ROOT

    spaces = {}
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        for method in ("es", "ns_knn", "ns_ae", "nsr_knn", "nsr_ae"):
            cfg = compose(config_name="config", overrides=[f"+tune={method}"], return_hydra_config=True)
            assert cfg.method.name == method and cfg.seed == 1000 and cfg.hydra.sweeper.trials == 20
            tuner.check_space(dict(cfg.hydra.sweeper.space))
            spaces[method] = set(cfg.hydra.sweeper.space)
    es = {"es.lr", "es.sigma"}
    assert spaces["es"] == es
    assert spaces["ns_knn"] == es | {"novelty.k", "novelty.archive_size"}
    assert spaces["ns_ae"] == es | {"novelty.sparsity", "novelty.hidden", "novelty.lr"}
    assert spaces["nsr_knn"] == spaces["ns_knn"] | {"pressure.patience", "pressure.delta"}
    assert spaces["nsr_ae"] == spaces["ns_ae"] | {"pressure.patience", "pressure.delta"}


def test_each_methods_best_is_re_run_on_the_evaluation_seeds_and_unequal_budgets_are_refused(tmp_path):
    from nsbench import tuning

    root = tmp_path / "results"
    for method, trials in (("es", 2), ("ns_knn", 2)):
        run_cli(f"+tune={method}", "env=inverted_pendulum", "budget=smoke", "rerun=off", "quiet=true",
                f"hydra.sweeper.trials={trials}",
                f"hydra.sweep.dir={tuning.study_dir(root, 'smoke', 'inverted_pendulum', method)}")
    t = tuning.trials(tuning.study_dir(root, "smoke", "inverted_pendulum", "es"))
    assert list(t["trial"]) == [1, 2] and list(t["best so far"]) == list(t["value"].cummax())
    best = tuning.best_overrides(tuning.study_dir(root, "smoke", "inverted_pendulum", "es"))
    assert [o.split("=")[0] for o in best] == ["es.lr", "es.sigma"]
    assert tuning.main(["tuned", "--root", str(root), "--budget", "smoke", "--env", "inverted_pendulum",
                        "--seeds", "0", "rerun=off", "quiet=true"]) == 0
    for method in ("es", "ns_knn"):
        (run,) = (root / "sweeps" / "tuned" / "smoke" / "inverted_pendulum" / method).glob("*/run.json")
        assert "seed=0" in run.parent.name and '"status": "complete"' in run.read_text()
    es_run = next((root / "sweeps" / "tuned" / "smoke" / "inverted_pendulum" / "es").glob("*/run.json")).parent
    assert all(o in es_run.name for o in best)  # the best trial's parameters, on an evaluation seed
    run_cli("+tune=ns_knn", "env=inverted_pendulum", "budget=smoke", "rerun=off", "quiet=true",
            "hydra.sweeper.trials=3", f"hydra.sweep.dir={tuning.study_dir(root, 'smoke', 'inverted_pendulum', 'ns_knn')}")
    assert tuning.main(["tuned", "--root", str(root), "--budget", "smoke", "--env", "inverted_pendulum"]) == 2


def test_a_bundle_keeps_each_studys_trials_in_order_and_reads_them_as_the_folders_do(tmp_path):
    """The tuning curve's order lives in optuna.db, not in the run folders: pack keeps it."""
    from nsbench import packing
    from nsbench.analysis import data

    root = tmp_path / "results"
    for method in ("es", "ns_knn"):
        tune = [a.replace("+tune=es", f"+tune={method}") for a in ARGS]
        run_cli(*tune, "hydra.sweeper.trials=2", f"hydra.sweep.dir={root}/sweeps/tune/smoke/inverted_pendulum/{method}")
    path = packing.pack([root], tmp_path / "b.parquet")
    folders, bundled = data.Results(root), data.Results(tmp_path / "none", path)
    assert folders.study_folders("smoke") == bundled.study_folders("smoke") == [
        "sweeps/tune/smoke/inverted_pendulum/es", "sweeps/tune/smoke/inverted_pendulum/ns_knn"]
    for folder in folders.study_folders("smoke"):
        record = bundled.study(folder)
        assert record == folders.study(folder) and [t["number"] for t in record] == [0, 1]
        assert [t["value"] for t in record] == [t.value for t in _trials(root / folder)]
