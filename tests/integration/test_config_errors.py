"""Bad input: one line naming key, value and what is allowed; exit 2; no complete-looking run."""

import pytest

from tests.helpers import run_cli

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
