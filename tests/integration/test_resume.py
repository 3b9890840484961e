"""Killed runs resume from their checkpoint and end bit for bit where an uninterrupted run ends."""

import pandas as pd

from nsbench.metrics import TIMING
from tests.helpers import kill_after_checkpoint, run_cli

ARGS = ["env=half_cheetah", "method=nsr_ae", "budget=smoke", "rerun=off", "generations=12", "checkpoint_every=2",
        "es.population=30", "pressure.patience=2"]


def test_sigkill_then_rerun_resumes_and_matches_uninterrupted(tmp_path):
    whole = tmp_path / "whole"
    run_cli(*ARGS, f"hydra.run.dir={whole}")

    killed = tmp_path / "killed"
    done_before = kill_after_checkpoint(ARGS, killed, rows=5, timeout=120)
    assert done_before < 12, "the run finished before it could be killed; make it longer"

    again = run_cli(*ARGS, f"hydra.run.dir={killed}")
    assert "resuming" in again.stdout
    a = pd.read_csv(whole / "metrics.csv").drop(columns=list(TIMING))
    b = pd.read_csv(killed / "metrics.csv").drop(columns=list(TIMING))
    pd.testing.assert_frame_equal(a, b)
    assert not (killed / "checkpoint.pt").exists()  # a complete run keeps results, not the checkpoint


def test_a_resume_under_other_kernels_says_so_and_keeps_the_earlier_ones(tmp_path):
    """A run resumed on a CPU whose kernels differ (nsbench/kernels.py) warns, naming what changed,
    and run.json keeps the earlier kernels with the generation they ended at."""
    import json

    killed = tmp_path / "killed"
    kill_after_checkpoint(ARGS, killed, rows=3, timeout=120)
    info = json.loads((killed / "run.json").read_text())
    info["kernels"] = {**info["kernels"], "blas": "openblas SkylakeX"}
    (killed / "run.json").write_text(json.dumps(info))
    again = run_cli(*ARGS, f"hydra.run.dir={killed}")
    assert "other floating-point kernels (blas 'openblas SkylakeX' -> " in again.stdout + again.stderr
    after = json.loads((killed / "run.json").read_text())
    (before,) = after["kernels_before"]
    assert before["blas"] == "openblas SkylakeX" and before["until_generation"] >= 2
    assert after["status"] == "complete" and after["kernels"]["blas"] != "openblas SkylakeX"


def test_relaunching_a_complete_run_trains_nothing(tmp_path):
    d = tmp_path / "r"
    run_cli("budget=smoke", "rerun=off", f"hydra.run.dir={d}")
    before = (d / "metrics.csv").read_bytes()
    out = run_cli("budget=smoke", "rerun=off", f"hydra.run.dir={d}")
    assert "already complete" in out.stdout
    assert (d / "metrics.csv").read_bytes() == before
    changed = run_cli("budget=smoke", "rerun=off", "seed=5", f"hydra.run.dir={d}")  # new config: runs again
    assert "complete: final performance" in changed.stdout


def test_relaunched_sweep_reruns_only_the_deleted_point(tmp_path):
    import shutil

    args = ["-m", "budget=smoke", "rerun=off", "quiet=true", "method=es,ns_knn", "seed=0,1",
            f"hydra.sweep.dir={tmp_path}"]
    run_cli(*args)
    victim = tmp_path / "method=ns_knn,seed=1"
    assert (victim / "run.json").exists()
    shutil.rmtree(victim)
    out = run_cli(*args)
    text = out.stdout + out.stderr
    assert text.count("already complete") == 3
    assert text.count("complete: final performance") == 1 and str(victim) in text
    assert "sweep: 4/4 grid points done" in text  # the progress line, here at the relaunch's end
    assert (victim / "run.json").exists()
