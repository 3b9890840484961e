"""A sweep's cost before it starts (--plan) and an ETA that weighs the points left by their steps."""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from nsbench.results import costs
from nsbench.run.lock import RunLock
from tests.helpers import ROOT, run_cli

SWEEP = ["+sweep=seq_length", "budget=smoke", "rerun=off", "quiet=true"]
HEAVY = ("torch", "scipy", "mujoco", "rerun", "pandas", "jax", "matplotlib")
# `python -m nsbench ARGS`, saying at its exit which heavy libraries it loaded
AS_NSBENCH = ("import atexit, runpy, sys\n"
              f"atexit.register(lambda: print('loaded:', *(m for m in {HEAVY!r} if m in sys.modules), file=sys.stderr))\n"
              "sys.argv = ['nsbench', *sys.argv[1:]]\nrunpy.run_module('nsbench', run_name='__main__', alter_sys=True)")


def test_the_plan_counts_complete_running_and_left_points_and_trains_nothing(tmp_path):
    sweep_dir = tmp_path / "sweeps" / "seq_length" / "smoke"
    run_cli("-m", *SWEEP, "method=ns_knn", "behavior.length=50", f"hydra.sweep.dir={sweep_dir}")  # 1 point done
    running = sweep_dir / "behavior.length=100,method=ns_knn,seed=0"
    with RunLock(running):  # another launch is running this point
        proc = subprocess.run([sys.executable, "-c", AS_NSBENCH, *SWEEP, f"hydra.sweep.dir={sweep_dir}", "--plan"],
                              cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    # the complete run's files checked whole, the speeds read, the table printed: none of them loads pandas
    assert proc.stderr.splitlines()[-1] == "loaded:"
    out = proc.stdout
    row = next(line.split() for line in out.splitlines() if line.strip().startswith("hopper"))
    assert row[1:5] == ["12", "1", "1", "10"]  # 4 methods x 3 L x 1 seed: complete, running, left
    cap = 3 * (6 + 1) * 200  # smoke: generations x (population + 1) x episode cap
    assert int(row[5]) == 11 * cap
    assert "sweep: 12 grid points (1 complete, 1 running, 10 left)" in out
    assert "this sweep (1 runs)" in out  # the measured speed and where it comes from
    done = json.loads((sweep_dir / "behavior.length=50,method=ns_knn,seed=0" / "run.json").read_text())
    startup = done["pieces"][0]["startup_seconds"]  # the job's start to its first generation
    assert 0.5 < startup < done["finished"] - done["started"] + startup and "start-up per run" in out
    assert "start-up not included" not in out  # the done run's start-up is added to every point left
    assert sorted(p.name for p in sweep_dir.iterdir() if p.is_dir()) == [
        "behavior.length=100,method=ns_knn,seed=0", "behavior.length=50,method=ns_knn,seed=0"]


def test_a_plan_takes_the_sweeps_given_on_the_command_line(tmp_path):
    """A study's launch names its tasks and seeds on the command line (env=a,b seed=100,101): the plan
    is of that grid, the command line's values over the sweep file's."""
    proc = subprocess.run([sys.executable, "-m", "nsbench", "+sweep=methods", "budget=smoke", "rerun=off",
                           "env=inverted_pendulum,hopper", "seed=100,101", f"hydra.sweep.dir={tmp_path}", "--plan"],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    rows = {line.split()[0]: line.split() for line in proc.stdout.splitlines() if line.strip()}
    assert rows["inverted_pendulum"][1] == rows["hopper"][1] == "10"  # 5 methods x 2 seeds each
    assert "half_cheetah" not in rows and "sweep: 20 grid points" in proc.stdout
    # no run of either task measured its start-up here: the estimate says it leaves it out
    assert "; start-up not included for hopper, inverted_pendulum (no run's start-up measured yet)" in proc.stdout


def fake_sinfo(folder: Path, nodes: str) -> dict:
    """An environment whose `sinfo -h -N -o '%P %c %m'` prints `nodes` (a cluster of that shape), or
    fails where `nodes` is None (no SLURM here)."""
    folder.mkdir(parents=True, exist_ok=True)
    script = folder / "sinfo"
    script.write_text("#!/bin/sh\n" + (f"printf '{nodes}'\n" if nodes is not None else "exit 1\n"))
    script.chmod(0o755)
    return dict(os.environ, PATH=f"{folder}{os.pathsep}{os.environ['PATH']}")


@pytest.mark.parametrize("nodes,cpus,at_a_time", [
    ("cpu* 4 16000\\ncpu* 4 16000\\ngpu 64 512000\\n", 1, "8 jobs"),  # the default partition's two nodes
    ("cpu* 4 16000\\ncpu* 4 16000\\ngpu 64 512000\\n", 3, "2 jobs"),  # one 3-CPU task fits a node
    (None, 1, "256 jobs"),  # no SLURM answers: the array's parallelism, hydra-submitit-launcher's default
])
def test_a_plan_for_slurm_resolves_the_launchers_own_keys_and_counts_the_partitions_slots(tmp_path, nodes, cpus,
                                                                                          at_a_time):
    """launcher=slurm sets workers from ${hydra:launcher.cpus_per_task}: the plan must resolve it as
    Hydra's app does (it ended in 'HydraConfig was not set'); its ETA counts the tasks the
    partition's nodes hold at once (it said 256, SLURM's array limit, of a 2-core node)."""
    proc = subprocess.run([sys.executable, "-m", "nsbench", "+sweep=methods", "budget=smoke", "env=hopper", "seed=100",
                           "launcher=slurm", f"hydra.launcher.cpus_per_task={cpus}", f"hydra.sweep.dir={tmp_path / 's'}",
                           "--plan"], cwd=ROOT, capture_output=True, text=True, timeout=300,
                          env=fake_sinfo(tmp_path / "bin", nodes))
    assert proc.returncode == 0, proc.stderr
    assert "sweep: 5 grid points" in proc.stdout and f"{at_a_time} at a time" in proc.stdout


def test_a_bad_override_in_a_plan_is_one_line():
    proc = subprocess.run([sys.executable, "-m", "nsbench", "+sweep=nosuch", "--plan"], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1
    assert proc.stderr.startswith("nsbench: error:") and "nosuch" in proc.stderr


@pytest.mark.parametrize("overrides, says", [
    (["es.sigma=-1"], "es.sigma=-1: must be > 0"),
    (["es.population=7"], "es.population=7: must be even with es.mirrored=true"),
    (["+es.sigm=0.1"], "es.sigm=0.1: not a key of es; did you mean es.sigma?"),
    (["-m", "seed=0,1,-2"], "seed=-2: must be an integer >= 0"),
])
def test_a_plan_refuses_what_a_run_would_refuse(tmp_path, overrides, says):
    """A plan of a command that cannot launch once said "the same command without --plan
    launches it": every point's config is validated as its run validates it."""
    from nsbench.config import ConfigError
    from nsbench.launch import plan

    with pytest.raises(ConfigError, match=re.escape(says)):
        plan.main([*overrides, "budget=smoke", f"hydra.sweep.dir={tmp_path}", "--plan"])


def test_the_eta_is_never_less_than_the_longest_point_left():
    """256 SLURM slots for 70 points: the sweep takes as long as its longest run, not the sum over 256."""
    points = [costs.Point(f"seed={i}", "a", "mujoco", "", 1000) for i in range(70)]
    sp = costs.Speeds([{"name": "x", "task": "a", "env_steps": 1000, "wall_seconds": 100.0}], {}, points)
    assert costs.eta_seconds(points, sp, {}, parallel=256) == pytest.approx(100.0)
    assert costs.eta_seconds(points, sp, {}, parallel=7) == pytest.approx(70 * 100.0 / 7)


def test_the_eta_weighs_the_points_left_by_their_steps():
    """Two tasks: 10 cheap points (1,000 steps) then 10 dear ones (100,000 steps), at one speed per
    step. After the first cheap point a mean over points would say 19 x 1 s; the truth is
    9 x 1 s + 10 x 100 s. Within 20%, with the dear task's speed known or not."""
    rate = 1000.0  # steps per run-second
    points = [costs.Point(f"task=a,seed={i}", "a", "mujoco", "task=a", 1000) for i in range(10)]
    points += [costs.Point(f"task=b,seed={i}", "b", "mujoco", "task=b", 100_000) for i in range(10)]
    here = [{"name": "task=a,seed=0", "task": "a", "env_steps": 1000, "wall_seconds": 1000 / rate}]
    state = {p.name: "complete" if p.name == "task=a,seed=0" else "left" for p in points}
    truth = 9 * 1.0 + 10 * 100.0
    for before in ({}, {"b": {"rate": rate, "fill": 1.0, "source": "other sweeps here (3 runs)"}}):
        eta = costs.eta_seconds(points, costs.Speeds(here, before, points), state, parallel=1)
        assert eta == pytest.approx(truth, rel=0.2)
    two = costs.eta_seconds(points, costs.Speeds(here, {}, points), state, parallel=2)
    assert two == pytest.approx(truth / 2, rel=0.2)


def test_a_tasks_early_ends_shrink_its_expected_steps():
    points = [costs.Point(f"seed={i}", "hopper", "mujoco", "", 10_000) for i in range(3)]
    here = [{"name": "seed=0", "task": "hopper", "env_steps": 2500, "wall_seconds": 1.0}]
    sp = costs.Speeds(here, {}, points)
    assert sp.expected_steps(points[1]) == 2500 and sp.seconds(points[1]) == pytest.approx(1.0)


def test_a_runs_start_up_is_added_to_the_time_each_point_left_will_take():
    """Small runs are mostly start-up (imports, Hydra, building the run): an estimate from steps alone
    was 30x under for them. A task's measured start-up is added per point; unmeasured, nothing."""
    points = [costs.Point(f"seed={i}", "hopper", "mujoco", "", 1000) for i in range(3)]
    run = {"name": "seed=0", "task": "hopper", "env_steps": 1000, "wall_seconds": 0.5}
    assert costs.Speeds([{**run, "startup": 6.0}], {}, points).seconds(points[1]) == pytest.approx(0.5 + 6.0)
    before = {"hopper": {"rate": 2000.0, "fill": 1.0, "source": "other sweeps here (2 runs)", "startup": 4.0}}
    assert costs.Speeds([], before, points).seconds(points[1]) == pytest.approx(0.5 + 4.0)
    assert costs.Speeds([run], {}, points).seconds(points[1]) == pytest.approx(0.5)
    assert costs.Speeds([{**run, "startup": None}], {}, points).seconds(points[1]) == pytest.approx(0.5)


def test_every_sweep_prints_its_plan_line_as_it_starts(tmp_path):
    proc = run_cli("-m", *SWEEP, "method=ns_knn", "behavior.length=50,100", f"hydra.sweep.dir={tmp_path}")
    text = proc.stdout + proc.stderr
    assert "sweep: 2 grid points (0 complete, 0 running, 2 left), at most 8,400 env steps to go" in text
    state = json.loads((tmp_path / ".progress.json").read_text())
    assert [p["steps_cap"] for p in state["points"]] == [4200, 4200]
    assert "sweep: 2/2 grid points done" in text


def test_a_published_run_of_unknown_wall_seconds_does_not_inflate_a_tasks_speed(tmp_path, monkeypatch):
    """Runs resumed before wall_time was checkpointed have wall_seconds null in run.json: their
    steps without their seconds would make the task look faster than it ran."""
    from nsbench.results import bundle

    # three runs of two generations as a bundle stores them (run.* and cfg.* on every row): one whole, one
    # with wall_seconds null, one whose rows lack wall_time (resumed before it was checkpointed)
    rows = pd.DataFrame({"run_dir": ["a", "a", "b", "b", "c", "c"], "run.status": ["complete"] * 6,
                         "run.env_steps": [1000, 1000, 10_000, 10_000, 20_000, 20_000],
                         "run.wall_seconds": [1.0, 1.0, float("nan"), float("nan"), 2.0, 2.0],
                         "wall_time": [0.5, 1.0, 1.0, 2.0, float("nan"), 2.0], "cfg.env.name": ["hopper"] * 6,
                         "cfg.generations": [2] * 6, "cfg.es.population": [9] * 6, "cfg.env.max_episode_steps": [1000] * 6})
    # read_columns' form: lists, a null as None (Parquet stores pandas' NaN as null)
    monkeypatch.setattr(bundle, "read_columns", lambda path, columns: {
        c: [None if isinstance(v, float) and v != v else v for v in rows[c].tolist()] for c in columns})
    (tmp_path / "b.parquet").write_bytes(b"")
    published = costs._published_runs(tmp_path / "b.parquet")
    assert len(published) == 1 and published[0]["env_steps"] / published[0]["wall_seconds"] == pytest.approx(1000.0)


def _complete_run(d: Path, task: str, steps: int, seconds: float) -> None:
    (d / ".hydra").mkdir(parents=True)
    (d / "run.json").write_text(json.dumps({"status": "complete", "env_steps": steps, "wall_seconds": seconds}))
    (d / ".hydra" / "config.yaml").write_text(f"env: {{name: {task}, max_episode_steps: 10}}\ngenerations: 1\nes: {{population: 9}}\n")


def test_speeds_from_other_sweeps_are_read_only_within_the_results_layout(tmp_path, monkeypatch):
    """results/sweeps/<sweep>/<budget>: its neighbours' runs give a task's speed. A sweep folder of
    one's own has no neighbours: its grandparent was searched to the bottom (from /tmp/x, the whole
    file system; in the test suite every earlier test's runs, minutes per sweep)."""
    monkeypatch.setattr(costs, "_published_runs", lambda: [])
    _complete_run(tmp_path / "results" / "sweeps" / "methods" / "quick" / "a", "walker", 900, 3.0)
    here = tmp_path / "results" / "sweeps" / "sparsity" / "quick"
    assert costs.rates_before(here)["walker"]["rate"] == pytest.approx(300.0)
    assert costs.rates_before(here)["walker"]["source"] == "other sweeps here (1 runs)"
    tuned = tmp_path / "results" / "sweeps" / "tuned" / "quick"  # launch/tuning.py: tuned/<budget>/<env>/<method>
    _complete_run(tuned / "hopper" / "es" / "c", "hopper", 800, 2.0)
    assert costs.rates_before(tuned / "hopper" / "ns_ae")["hopper"]["rate"] == pytest.approx(400.0)
    _complete_run(tmp_path / "mine" / "other" / "b", "walker", 900, 3.0)  # not nsbench's layout
    assert costs.rates_before(tmp_path / "mine" / "sweep") == {}
    _complete_run(tmp_path / "home" / "b" / "c", "walker", 900, 3.0)  # a folder named sweeps, below its root
    assert costs.rates_before(tmp_path / "home" / "sweeps" / "x") == {}


def test_the_published_speeds_are_those_of_the_bundles_runs():
    """The plan reads a few columns of the published bundle, not every run's rows: the same speeds."""
    from nsbench.results import bundle

    runs = bundle.tidy(costs.PUBLISHED, per="run")
    runs = runs[runs["wall_seconds"].notna()]
    published = costs._published_runs()
    assert len(published) == len(runs) and sum(r["env_steps"] for r in published) == runs["env_steps"].sum()
    assert sum(r["wall_seconds"] for r in published) == pytest.approx(runs["wall_seconds"].sum())
    assert {r["task"] for r in published} == set(runs["env.name"])


def test_a_plan_for_ray_counts_this_machines_cores_over_each_tasks(tmp_path):
    """launcher=ray runs a task of remote.num_cpus per grid point: its ETA said 1 job at a time."""
    import os

    proc = subprocess.run([sys.executable, "-m", "nsbench", "+sweep=methods", "budget=smoke", "env=hopper", "seed=100",
                           "launcher=ray", f"hydra.sweep.dir={tmp_path}", "--plan"], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    n = os.cpu_count()
    assert f"{n} job{'s' if n != 1 else ''} at a time" in proc.stdout


def test_a_plan_composes_with_a_config_folder_of_ones_own(tmp_path):
    """--config-dir (either spelling) adds the user's folder to every composition, each point's too;
    Hydra's other config flags are refused in one line (the plan composes nsbench's config.yaml)."""
    (tmp_path / "mine" / "method").mkdir(parents=True)
    (tmp_path / "mine" / "method" / "ns_half.yaml").write_text(
        "# @package _global_\ndefaults:\n  - /novelty: knn\n  - /pressure: novelty\nmethod:\n  name: ns_half\n")
    d = tmp_path / "sweep"
    for flag in (["--config-dir", str(tmp_path / "mine")], [f"--config-dir={tmp_path / 'mine'}"]):
        proc = subprocess.run([sys.executable, "-m", "nsbench", *flag, "-m", "method=ns_half,es", "budget=smoke",
                               f"hydra.sweep.dir={d}", "--plan"], cwd=ROOT, capture_output=True, text=True, timeout=300)
        assert proc.returncode == 0, proc.stderr[-2000:]
        assert "sweep: 2 grid points (0 complete, 0 running, 2 left)" in proc.stdout
    proc = subprocess.run([sys.executable, "-m", "nsbench", "-cn", "other", "--plan"], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 2 and proc.stderr.strip().splitlines()[-1] == (
        "nsbench: error: -cn: --plan composes nsbench's config.yaml; it takes --config-dir FOLDER, not -cn")
    assert not d.exists()


def test_a_plan_of_a_tuning_study_before_its_first_trial_says_the_trials_declared(tmp_path):
    """A tuning study's points are the trials Optuna asks for: before the first, none (the plan
    once failed there with KeyError 'complete')."""
    proc = subprocess.run([sys.executable, "-m", "nsbench", "+tune=es", "env=inverted_pendulum", "budget=smoke",
                           "hydra.sweeper.trials=7", f"hydra.sweep.dir={tmp_path / 'study'}", "--plan"],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "(a tuning study: 7 trials declared (hydra.sweeper.trials), 0 of them run so far;" in proc.stdout


def test_a_plan_of_the_maze_sweep_knows_nsbenchs_own_task(tmp_path):
    """The maze is registered by nsbench, not by gymnasium: the plan's config check must see it
    without a run having imported the task table first."""
    proc = subprocess.run([sys.executable, "-m", "nsbench", "+sweep=maze", "budget=smoke", "rerun=off",
                           f"hydra.sweep.dir={tmp_path}", "--plan"],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "sweep: 25 grid points (0 complete, 0 running, 25 left)" in proc.stdout
