"""End to end through `python -m nsbench`, as a user types it."""

import json

import pandas as pd
import pytest

from nsbench.core.metrics import TIMING
from nsbench.results import tables
from tests.helpers import run_cli

METHODS = ["es", "ns_knn", "ns_ae", "nsr_knn", "nsr_ae"]


@pytest.mark.parametrize("env", ["inverted_pendulum", "hopper"])
def test_every_method_runs_smoke_and_writes_complete_results(tmp_path, env):
    for method in METHODS:
        d = tmp_path / method
        run_cli(f"env={env}", f"method={method}", "budget=smoke", "rerun=off", f"hydra.run.dir={d}")
        info = json.loads((d / "run.json").read_text())
        assert info["status"] == "complete" and info["generations_done"] == 3
        assert (d / "learning_curve.png").stat().st_size > 0
        assert not (d / ".lock").exists()  # a finished run keeps no lock file
        df = tables.load(d)
        assert len(df) == 3 and df["method.name"].eq(method).all() and df["env.name"].eq(env).all()
        for col in ("generation", "env_steps", "wall_time", "centre_return", "pop_return_mean", "pop_return_max",
                    "novelty_mean", "novelty_max", "w", "model_loss"):
            assert col in df
        if method == "es":
            assert df["novelty_mean"].isna().all() and (df["w"] == 1.0).all()
        else:
            assert df["novelty_mean"].notna().all()
        if method.startswith("ns_"):
            assert (df["w"] == 0.0).all()
        assert df["model_loss"].notna().all() == method.endswith("_ae")


def test_same_config_and_seed_gives_identical_metrics(tmp_path):
    frames = []
    for i in range(2):
        d = tmp_path / f"r{i}"
        run_cli("method=nsr_ae", "budget=smoke", "rerun=off", "generations=5", "pressure.patience=1",
                f"hydra.run.dir={d}")
        frames.append(pd.read_csv(d / "metrics.csv"))
    pd.testing.assert_frame_equal(frames[0].drop(columns=list(TIMING)), frames[1].drop(columns=list(TIMING)))
    other = tmp_path / "seed1"
    run_cli("method=nsr_ae", "budget=smoke", "rerun=off", "generations=5", "seed=1", f"hydra.run.dir={other}")
    assert not pd.read_csv(other / "metrics.csv")["centre_return"].equals(frames[0]["centre_return"])


def test_sparsity_sweep_smoke_one_complete_run_per_grid_point(tmp_path):
    sweep_dir = tmp_path / "sweep"
    run_cli("+sweep=sparsity", "budget=smoke", "rerun=off", "quiet=true", f"hydra.sweep.dir={sweep_dir}")
    runs = tables.load(sweep_dir, per="run")
    # 2 tasks (smoke) x 2 methods x 3 sparsities x 3 hidden configs x 1 seed
    assert len(runs) == 36 and runs["status"].eq("complete").all()
    grid = runs[["env.name", "method.name", "novelty.sparsity", "novelty.hidden", "seed"]].drop_duplicates()
    assert len(grid) == 36
    assert set(runs["novelty.sparsity"]) == {0.25, 0.5, 1.0}
    assert set(runs["novelty.hidden"]) == {"50", "100", "100,50"}


def test_one_and_two_workers_give_identical_metrics(tmp_path):
    frames = []
    for w in (1, 2):
        d = tmp_path / f"w{w}"
        run_cli("env=half_cheetah", "method=nsr_knn", "budget=smoke", "rerun=off", "es.obs_norm=true",
                "policy.stochastic=true", f"workers={w}", f"hydra.run.dir={d}")
        frames.append(pd.read_csv(d / "metrics.csv"))
    pd.testing.assert_frame_equal(frames[0].drop(columns=list(TIMING)), frames[1].drop(columns=list(TIMING)))


def test_sweep_summary_lists_every_grid_point_and_a_failure_does_not_stop_the_others(tmp_path):
    # one grid point names a gymnasium kwarg the env rejects: it fails, the others complete
    sweep_dir = tmp_path / "s"
    run_cli("-m", "budget=smoke", "rerun=off", "quiet=true", "method=es,ns_knn",
            "+env.kwargs.reset_noise_scale=0.01,-1e9x", f"hydra.sweep.dir={sweep_dir}")
    summary = pd.read_csv(sweep_dir / "summary.csv")
    assert len(summary) == 4
    assert (summary["status"] == "complete").sum() == 2
    failed = summary[summary["status"] != "complete"]
    assert len(failed) == 2 and failed["grid_point"].str.contains("-1e9x").all()
    assert pd.read_parquet(sweep_dir / "summary.parquet")["status"].tolist() == summary["status"].tolist()
    assert failed["error"].str.len().gt(0).all()
