"""hydra/sweeper=nsbench_optuna (make tune): the same trials for every method, a study that a
relaunch continues without repeating or losing a trial, and bad input refused before any run."""

import json
import signal
import subprocess
import sys
import time

import optuna
import pytest

from hydra_plugins.nsbench_optuna_sweeper import optuna_sweeper as tuner
from tests.helpers import ROOT, run_cli

ARGS = ["+tune=es", "env=inverted_pendulum", "budget=smoke", "rerun=off", "quiet=true"]


def _trials(sweep_dir):
    study = optuna.load_study(study_name="tune", storage=f"sqlite:///{sweep_dir / tuner.STUDY_FILE}")
    return study.get_trials(deepcopy=False)


def _runs(sweep_dir):
    return sorted(p.parent.name for p in sweep_dir.glob("*/run.json"))


CRASHABLE = ["hydra.sweeper.trials=3", "hydra.sweeper.batch=1", "hydra.sweeper.startup_trials=1", "generations=30"]


def _kill_while_a_trial_runs(args, sweep_dir, finished_before: int) -> None:
    """Start a study and SIGKILL it once `finished_before` trials are complete and the next one's
    run is under way with a checkpoint: the state a crash or a killed job leaves."""
    proc = subprocess.Popen([sys.executable, "-m", "nsbench", *args, f"hydra.sweep.dir={sweep_dir}"], cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 300
    while time.time() < deadline and proc.poll() is None:
        status = {}
        for p in sweep_dir.glob("*/run.json"):
            try:
                status[p.parent] = json.loads(p.read_text())["status"]
            except (ValueError, KeyError):  # being written
                pass
        done = sum(s == "complete" for s in status.values())
        if done == finished_before and any(s == "running" and (d / "checkpoint.pt").exists() for d, s in status.items()):
            break
        time.sleep(0.01)
    proc.kill()
    assert proc.wait() == -signal.SIGKILL, "the study ended before it could be killed mid-trial"


def test_two_methods_killed_mid_trial_resume_to_exactly_their_trials_as_unbroken_studies_would(tmp_path):
    """Killed in trial 2 (ES) and in trial 3 (NS-KNN), each relaunch finishes at exactly 3 trials,
    none repeated: the killed trial is asked again with its parameters and its run resumes from its
    checkpoint, and the trials after it (TPE modelling from trial 2 on) are those of an unbroken study."""
    for method, killed_in in (("es", 2), ("ns_knn", 3)):
        args = [a.replace("+tune=es", f"+tune={method}") for a in ARGS] + CRASHABLE
        whole, broken = tmp_path / method / "whole", tmp_path / method / "broken"
        run_cli(*args, f"hydra.sweep.dir={whole}")
        _kill_while_a_trial_runs(args, broken, finished_before=killed_in - 1)
        assert [t.state for t in _trials(broken)][-1] == optuna.trial.TrialState.RUNNING
        again = run_cli(*args, f"hydra.sweep.dir={broken}")
        assert "tune: 3/3 trials" in again.stdout + again.stderr
        done = [t for t in _trials(broken) if t.state == optuna.trial.TrialState.COMPLETE]
        unbroken = _trials(whole)
        assert len(done) == 3 and [t.params for t in done] == [t.params for t in unbroken]
        assert [t.value for t in done] == [t.value for t in unbroken]  # the resumed run bit for bit
        (left,) = [t for t in _trials(broken) if t.state == optuna.trial.TrialState.FAIL]
        assert left.number == killed_in - 1 and done[killed_in - 1].user_attrs["resumes"] == left.number
        assert _runs(whole) == _runs(broken) and len(_runs(broken)) == 3
    run_json = (broken / _runs(broken)[0] / ".hydra" / "config.yaml").read_text()
    assert "seed: 1000" in run_json  # the tuning seed, which no evaluation uses


def test_a_study_continues_only_under_the_config_its_trials_ran_with(tmp_path):
    run_cli(*ARGS, "hydra.sweeper.trials=1", f"hydra.sweep.dir={tmp_path}")
    out = run_cli(*ARGS, "generations=5", "hydra.sweeper.trials=2", f"hydra.sweep.dir={tmp_path}", check=False)
    assert out.returncode == 2 and len(_trials(tmp_path)) == 1
    assert out.stderr.strip().splitlines()[-1] == (
        f"nsbench: error: {tmp_path}: its trials ran with the overrides '{' '.join(ARGS)}', this launch has "
        f"'{' '.join(ARGS)} generations=5', which change what a trial computes; relaunch with the study's "
        "overrides, or give a new hydra.sweep.dir")
    again = run_cli(*[a for a in ARGS if a != "quiet=true"], "hydra.sweeper.trials=2", f"hydra.sweep.dir={tmp_path}")
    assert again.returncode == 0 and len(_trials(tmp_path)) == 2  # output keys may change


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

    import nsbench.launch.cli  # noqa: F401  (registers the sweeper)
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
    from nsbench.launch import tuning

    root = tmp_path / "results"
    for method, trials in (("es", 2), ("ns_knn", 2)):
        run_cli(f"+tune={method}", "env=inverted_pendulum", "budget=smoke", "rerun=off", "quiet=true",
                f"hydra.sweeper.trials={trials}",
                f"hydra.sweep.dir={tuning.study_dir(root, 'smoke', 'inverted_pendulum', method)}")
    t = tuning.trials(tuning.study_dir(root, "smoke", "inverted_pendulum", "es"))
    assert list(t["trial"]) == [1, 2] and list(t["best so far"]) == list(t["value"].cummax())
    best = tuning.best_overrides(tuning.study_dir(root, "smoke", "inverted_pendulum", "es"))
    assert [o.split("=")[0] for o in best] == ["es.lr", "es.sigma"]
    for bad in (["--seeds", "0,1000"], ["--seeds", "0", "seed=1000"]):  # a trial's seed: refused, nothing run
        assert tuning.main(["tuned", "--root", str(root), "--budget", "smoke", "--env", "inverted_pendulum", *bad]) == 2
    assert not (root / "sweeps" / "tuned").exists()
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
    from nsbench.analysis import data
    from nsbench.results import packing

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
