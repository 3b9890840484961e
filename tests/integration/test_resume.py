"""Killed runs resume from their checkpoint and end bit for bit where an uninterrupted run ends."""

import pandas as pd

from nsbench.core.metrics import TIMING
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
    # The clock goes on from the checkpoint: every row keeps its wall_time, which never goes back,
    # and run.json's wall_seconds counts the seconds of both pieces (the planner's speeds read it).
    wall = pd.read_csv(killed / "metrics.csv")["wall_time"]
    assert wall.notna().all() and wall.is_monotonic_increasing, wall.tolist()
    import json

    info = json.loads((killed / "run.json").read_text())
    assert info["wall_seconds"] >= wall.iloc[-1] > 0


def test_a_resume_under_other_kernels_says_so_and_keeps_the_earlier_ones(tmp_path):
    """A run resumed on a CPU whose kernels differ (nsbench/core/kernels.py) warns, naming what changed,
    and run.json keeps the earlier kernels with the generation they ended at."""
    import json

    killed = tmp_path / "killed"
    kill_after_checkpoint(ARGS, killed, rows=3, timeout=120)
    info = json.loads((killed / "run.json").read_text())
    info["kernels"] = {**info["kernels"], "blas": "openblas SkylakeX", "cpu": "Another CPU"}
    (killed / "run.json").write_text(json.dumps(info))
    again = run_cli(*ARGS, f"hydra.run.dir={killed}")
    said = again.stdout + again.stderr
    assert "other floating-point kernels (blas 'openblas SkylakeX' -> " in said
    assert "Another CPU" not in said  # the CPU's name decides no arithmetic: only the kernels are named
    after = json.loads((killed / "run.json").read_text())
    (before,) = after["kernels_before"]
    assert before["blas"] == "openblas SkylakeX" and before["until_generation"] >= 2
    assert after["status"] == "complete" and after["kernels"]["blas"] != "openblas SkylakeX"


def test_a_run_begun_under_other_kernels_is_not_resumed_under_these(tmp_path):
    """A run begun with kernels=native is not resumed by a pinned process (it would go on with
    other numbers than the unbroken run's): one line naming both policies, exit 2, the folder as it
    was; resumed with kernels=native it completes."""
    import json

    killed = tmp_path / "killed"
    kill_after_checkpoint([*ARGS, "kernels=native"], killed, rows=3, timeout=120)
    before = {name: (killed / name).read_bytes() for name in ("run.json", "metrics.csv", "checkpoint.pt")}
    refused = run_cli(*ARGS, f"hydra.run.dir={killed}", check=False)
    assert refused.returncode == 2, refused.stderr
    line = refused.stderr.strip().splitlines()[-1]
    assert line.startswith(f"nsbench: error: {killed} holds a run begun under kernels=native, and this process "
                           "computes with kernels=pinned"), line
    assert {name: (killed / name).read_bytes() for name in before} == before
    run_cli(*ARGS, "kernels=native", f"hydra.run.dir={killed}")
    info = json.loads((killed / "run.json").read_text())
    assert info["status"] == "complete" and info["kernels"]["policy"] == "native"


def test_relaunching_a_complete_run_trains_nothing(tmp_path):
    d = tmp_path / "r"
    run_cli("budget=smoke", "rerun=off", f"hydra.run.dir={d}")
    before = (d / "metrics.csv").read_bytes()
    out = run_cli("budget=smoke", "rerun=off", f"hydra.run.dir={d}")
    assert "already complete" in out.stdout
    assert (d / "metrics.csv").read_bytes() == before
    config = (d / ".hydra" / "config.yaml").read_bytes()
    changed = run_cli("budget=smoke", "rerun=off", "seed=5", f"hydra.run.dir={d}", check=False)
    assert changed.returncode == 2 and "holds a run of another config" in changed.stderr
    assert len(changed.stderr.strip().splitlines()) == 1 and "nothing was run" in changed.stderr
    assert (d / "metrics.csv").read_bytes() == before  # the result is kept, and so is the config it ran
    assert (d / ".hydra" / "config.yaml").read_bytes() == config


def test_a_sweep_relaunched_with_another_config_under_its_runs_is_refused_before_any_job(tmp_path):
    """A config changed under a sweep's complete runs without changing its folder names (a budget
    key, a config file edited): the launch stops in one line naming a folder, before Hydra writes
    any job's .hydra/config.yaml; every run and its config stay as they were."""
    args = ["-m", "budget=smoke", "rerun=off", "quiet=true", "method=es,ns_knn", f"hydra.sweep.dir={tmp_path}"]
    run_cli(*args)
    kept = {p: p.read_bytes() for p in sorted(tmp_path.glob("method=*/*")) + sorted(tmp_path.glob("method=*/.hydra/*"))
            if p.is_file() and p.name != "main.log"}
    out = run_cli(*args, "budget.sweep_envs=hopper", check=False)  # part of every run's identity
    assert out.returncode == 2
    assert "method=es holds a run of another config" in out.stderr and "(and 1 more folders)" in out.stderr
    assert {p: p.read_bytes() for p in kept} == kept
    assert "already complete" not in out.stdout + out.stderr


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


def test_a_killed_run_of_another_config_is_kept_for_its_own_resume(tmp_path):
    """Killed while running (status running, a checkpoint): a relaunch with another config would
    have started from nothing over it; it is refused and the same command as before resumes it."""
    killed = tmp_path / "killed"
    kill_after_checkpoint(ARGS, killed, rows=3, timeout=120)
    kept = [killed / "metrics.csv", killed / "checkpoint.pt", killed / ".hydra" / "config.yaml"]
    before = {p: p.read_bytes() for p in kept}
    other = run_cli(*ARGS, "pressure.patience=3", f"hydra.run.dir={killed}", check=False)
    assert other.returncode == 2 and "holds a run of another config" in other.stderr
    assert {p: p.read_bytes() for p in kept} == before  # stopped before Hydra wrote the new config
    assert "resuming" in run_cli(*ARGS, f"hydra.run.dir={killed}").stdout


def test_the_runner_keeps_another_configs_run_when_a_job_meets_one(tmp_path):
    """The runner's own guard, for a job the launch-time check could not see (a folder filled
    after the launch began): another config's complete or resumable run is never begun again."""
    import json

    import pytest

    from nsbench.run.runner import OtherConfigRun, completed
    from tests.helpers import smoke_config

    (tmp_path / "run.json").write_text(json.dumps({"status": "complete", "config_hash": "0" * 16}))
    with pytest.raises(OtherConfigRun, match="holds a run of another config"):
        completed(smoke_config(), tmp_path)
    (tmp_path / "run.json").write_text(json.dumps({"status": "running", "config_hash": "0" * 16}))
    assert completed(smoke_config(), tmp_path) is None  # nothing to resume: it may be run again
    (tmp_path / "checkpoint.pt").write_bytes(b"")
    with pytest.raises(OtherConfigRun):
        completed(smoke_config(), tmp_path)


def _sweep_with_a_kept_run(tmp_path, status="complete"):
    import json

    d = tmp_path / "method=es"
    d.mkdir(parents=True)
    (d / "run.json").write_text(json.dumps({"status": status, "config_hash": "0" * 16}))
    return d


def test_a_check_that_cannot_compare_refuses_rather_than_passes(tmp_path, monkeypatch, capsys):
    """A composition that fails inside the check (Hydra turns a callback's exception into a
    warning) must stop the launch, not let it overwrite what it could not compare."""
    import json

    import pytest
    from hydra import compose, initialize_config_dir

    from nsbench.config import compose as composing
    from nsbench.config.store import CONF_DIR
    from nsbench.config.sweep_grid import point_names
    from nsbench.launch import relaunch

    def broken(overrides):
        raise RuntimeError("composition failed")

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        config = compose(config_name="config", overrides=["+sweep=methods", "budget=smoke",
                                                          f"hydra.sweep.dir={tmp_path}"], return_hydra_config=True)
        d = tmp_path / point_names(config)[0]
        d.mkdir()
        (d / "run.json").write_text(json.dumps({"status": "complete", "config_hash": "0" * 16}))
        assert [f[:2] for f in relaunch.other_config_runs(config, composing.compose_in_app)] == [(str(d), "0" * 16)]
        monkeypatch.setattr(composing.GroupedComposer, "__call__", lambda self, overrides: broken(overrides))
        with pytest.raises(SystemExit) as stop:
            relaunch.check_sweep(config)
    assert stop.value.code == 2
    err = capsys.readouterr().err  # this refusal, not another config's (a composer nobody calls still exits 2)
    assert "cannot compare this launch's configs" in err and "composition failed" in err, err


def test_the_check_resolves_the_launchers_keys_before_any_job(tmp_path):
    """launcher=slurm's workers read ${hydra:launcher.cpus_per_task}, which Hydra sets only per
    job: the check still compares, and refuses before anything is submitted."""
    _sweep_with_a_kept_run(tmp_path)
    out = run_cli("-m", "budget=smoke", "rerun=off", "quiet=true", "method=es", "launcher=slurm",
                  f"hydra.sweep.dir={tmp_path}", check=False)
    assert out.returncode == 2, out.stderr[-2000:]
    assert "method=es holds a run of another config (config_hash 0000000000000000" in out.stderr


def test_a_paper_sweep_the_budget_does_not_define_is_refused_and_the_way_to_add_it_works(tmp_path):
    """budget=long defines the methods sweep only: +sweep=sparsity there is refused before its
    folder is made, and the line's own way to add it passes the check."""
    from hydra import compose, initialize_config_dir

    from nsbench.config.store import CONF_DIR
    from nsbench.launch import relaunch

    out = run_cli("+sweep=sparsity", "budget=long", f"hydra.sweep.dir={tmp_path}/s", check=False, timeout=120)
    assert out.returncode == 2 and not (tmp_path / "s").exists()
    line = out.stderr.strip()
    assert line == ("nsbench: error: +sweep=sparsity: budget=long does not define it (budget.sweeps: methods); run it "
                    "at a budget that does, or add it: 'budget.sweeps=\"methods,sparsity\"'")
    suggested = line.rsplit(" ", 1)[1].strip("'")  # as a shell passes it on
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        config = compose(config_name="config", overrides=["+sweep=sparsity", "budget=long", suggested,
                                                          f"hydra.sweep.dir={tmp_path}/s"], return_hydra_config=True)
    relaunch.check_budget(config)  # no SystemExit


def test_a_sweep_over_a_glob_is_relaunched_like_any_other(tmp_path):
    """Hydra's glob(...) needs the app's config loader to list a group: the check parses the grid
    with it, so such a sweep resumes instead of being refused as 'cannot compare'."""
    args = ["-m", "budget=smoke", "rerun=off", "quiet=true", "generations=2", "method=glob(ns_knn)",
            f"hydra.sweep.dir={tmp_path}"]
    run_cli(*args)
    again = run_cli(*args)
    assert "already complete" in again.stdout + again.stderr


def test_a_fleet_job_that_meets_another_configs_run_fails_and_leaves_it_as_it_was(tmp_path):
    import json

    from nsbench.run.fleet import FleetJob, run_fleet
    from tests.helpers import smoke_config

    kept = tmp_path / "kept"
    kept.mkdir()
    (kept / "run.json").write_text(json.dumps({"status": "complete", "config_hash": "0" * 16}))
    jobs = [FleetJob(smoke_config(plot=False), kept), FleetJob(smoke_config(plot=False), tmp_path / "fresh")]
    run_fleet(jobs)
    assert sorted(p.name for p in kept.iterdir() if p.name != ".lock") == ["run.json"]  # no error.txt, no metrics
    assert json.loads((tmp_path / "fresh" / "run.json").read_text())["status"] == "complete"


def test_a_resume_keeps_where_each_piece_of_the_run_was_made_from(tmp_path):
    """run.json's pieces: the commit, uncommitted changes and start of each stretch; the first piece's
    commit stays on top and any dirty piece marks the run dirty (a confirmatory study's audit reads them)."""
    import json

    run_dir = tmp_path / "run"
    kill_after_checkpoint(ARGS, run_dir, rows=5, timeout=120)
    info = json.loads((run_dir / "run.json").read_text())
    first = dict(info["pieces"][0], git_commit="0" * 40, git_dirty=True, began=1.0)  # as if made elsewhere, dirty
    (run_dir / "run.json").write_text(json.dumps({**info, "pieces": [first], "git_commit": "0" * 40}))
    run_cli(*ARGS, f"hydra.run.dir={run_dir}")
    done = json.loads((run_dir / "run.json").read_text())
    assert done["status"] == "complete" and len(done["pieces"]) == 2
    assert done["pieces"][0] == first and done["git_commit"] == "0" * 40 and done["git_dirty"] is True
    assert 0 < done["pieces"][1]["from_generation"] < 12 and done["pieces"][1]["began"] > 1.0
