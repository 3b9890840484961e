"""The same smoke sweep through Hydra's launchers gives the same metrics as a sequential run."""

import importlib.util
import json
import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest

from nsbench.core.metrics import TIMING
from nsbench.results import run_folder, tables
from nsbench.run import stopping
from tests.helpers import ROOT, run_cli, sweep_metrics


@pytest.mark.parametrize("launcher,module", [
    ("local", "hydra_plugins.hydra_joblib_launcher"),
    ("submitit_local", "hydra_plugins.hydra_submitit_launcher"),
    ("ray", "hydra_plugins.hydra_ray_launcher"),
    ("fleet", "hydra_plugins.nsbench_fleet_launcher"),
])
def test_launcher_matches_sequential(tmp_path, launcher, module):
    if importlib.util.find_spec(module.split(".")[0]) is None or importlib.util.find_spec(module) is None:
        pytest.skip(f"{module} not installed (make installs every launcher; nsbench says how: launcher={launcher})")
    base = sweep_metrics(tmp_path, "basic")
    other = sweep_metrics(tmp_path, launcher)
    assert len(base) == 4 * 3 and other["status"].eq("complete").all()
    pd.testing.assert_frame_equal(base, other, check_like=True)


FLEET = ["-m", "env=half_cheetah", "method=es,nsr_knn", "seed=0", "budget=smoke", "rerun=off", "quiet=true",
         "generations=10", "checkpoint_every=2", "es.population=20"]


def test_fleet_sweep_killed_then_relaunched_resumes_every_run_and_matches_basic(tmp_path):
    """launcher=fleet: one process for the sweep; SIGKILL mid-way; the same command resumes every
    run from its checkpoint and ends where the basic launcher's sweep ends; a third launch trains nothing."""
    run_cli(*FLEET, "launcher=basic", f"hydra.sweep.dir={tmp_path / 'basic'}")
    d = tmp_path / "fleet"
    args = [sys.executable, "-m", "nsbench", *FLEET, "launcher=fleet", f"hydra.sweep.dir={d}"]
    proc = subprocess.Popen(args, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 180
    while time.time() < deadline and len(list(d.glob("*/checkpoint.pt"))) < 2:
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert len(list(d.glob("*/checkpoint.pt"))) == 2, "no checkpoints before the kill; make the runs longer"
    again = run_cli(*FLEET, "launcher=fleet", f"hydra.sweep.dir={d}")
    assert again.stdout.count("resuming") + again.stderr.count("resuming") == 2
    a, b = (tables.load(p).drop(columns=[*TIMING, *run_folder.WHEN, "hydra.launcher"], errors="ignore") for p in (tmp_path / "basic", d))
    for df in (a, b):
        df["run_dir"] = df["run_dir"].str.rsplit("/", n=1).str[-1]
    assert b["status"].eq("complete").all() and len(b) == 2 * 10
    pd.testing.assert_frame_equal(a.sort_values(["run_dir", "generation"]).reset_index(drop=True),
                                  b.sort_values(["run_dir", "generation"]).reset_index(drop=True), check_like=True)
    third = run_cli(*FLEET, "launcher=fleet", f"hydra.sweep.dir={d}")
    assert (third.stdout + third.stderr).count("already complete") == 2


def test_fleet_sweep_stopped_by_sigterm_checkpoints_every_run_and_resumes(tmp_path):
    """SIGTERM to the fleet's process group (SLURM, kill -TERM -PGID): every run stops after the
    generation in progress with its checkpoint written and run.json 'interrupted'; exit 143."""
    d = tmp_path / "fleet"
    args = [sys.executable, "-m", "nsbench", *FLEET, "launcher=fleet", f"hydra.sweep.dir={d}"]
    proc = subprocess.Popen(args, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    deadline = time.time() + 180
    while time.time() < deadline and len(list(d.glob("*/checkpoint.pt"))) < 2:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 143, err[-2000:]
    assert "nsbench: interrupted: SIGTERM; every run's checkpoint written" in err
    infos = [json.loads(p.read_text()) for p in d.glob("*/run.json")]
    assert [i["status"] for i in infos] == ["interrupted", "interrupted"], infos
    again = run_cli(*FLEET, "launcher=fleet", f"hydra.sweep.dir={d}")
    assert (again.stdout + again.stderr).count("resuming") == 2
    assert tables.load(d)["status"].eq("complete").all()


@pytest.mark.parametrize("launcher,module", [("local", "hydra_plugins.hydra_joblib_launcher"),
                                             ("submitit_local", "hydra_plugins.hydra_submitit_launcher")])
def test_kill_of_a_sweep_whose_jobs_run_in_worker_processes_stops_every_worker_cleanly(tmp_path, launcher, module):
    """`kill <pid>` of the launching process only (not its group): its workers once ran on unseen.
    Now each run stops after the generation in progress, checkpointed and 'interrupted', no worker
    is left, exit 143; the same command resumes both."""
    if importlib.util.find_spec(module.split(".")[0]) is None or importlib.util.find_spec(module) is None:
        pytest.skip(f"{module} not installed")
    d = tmp_path / launcher
    args = [sys.executable, "-m", "nsbench", *FLEET, f"launcher={launcher}", f"hydra.sweep.dir={d}"]
    proc = subprocess.Popen(args, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.time() + 180
    while time.time() < deadline and len(list(d.glob("*/checkpoint.pt"))) < 2:
        time.sleep(0.05)
    workers = stopping.child_pids(proc.pid)
    assert workers, "no worker processes to stop"
    os.kill(proc.pid, signal.SIGTERM)
    said, _ = proc.communicate(timeout=120)
    assert proc.returncode == 143, said[-2000:]
    assert "SIGTERM: passed on to the sweep's" in said
    assert not [pid for pid in workers if os.path.exists(f"/proc/{pid}")], "a worker outlived the kill"
    infos = [json.loads(p.read_text()) for p in d.glob("*/run.json")]
    assert [i["status"] for i in infos] == ["interrupted", "interrupted"], infos
    run_cli(*FLEET, f"launcher={launcher}", f"hydra.sweep.dir={d}")
    infos = [json.loads(p.read_text()) for p in d.glob("*/run.json")]
    assert [(i["status"], len(i["pieces"]) > 1) for i in infos] == [("complete", True)] * 2  # resumed, not begun again


def test_a_bad_fleet_thread_count_is_one_line_and_makes_no_run_folder(tmp_path):
    d = tmp_path / "sweep"
    proc = subprocess.run([sys.executable, "-m", "nsbench", "-m", "budget=smoke", "rerun=off", "quiet=true",
                           "env=inverted_pendulum", "method=es", "launcher=fleet", "hydra.launcher.threads=0",
                           f"hydra.sweep.dir={d}"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines()[-1] == ("nsbench: error: hydra.launcher.threads=0: allowed: a whole "
                                                    "number >= 1, or null (the cores on backend=mjx, else 1)")
    assert not [p for p in d.glob("*") if p.is_dir()]  # no grid point's folder


def test_the_fleets_thread_count_reaches_the_fleet_through_hydra(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "nsbench", "-m", "budget=smoke", "rerun=off", "quiet=true",
                           "env=inverted_pendulum", "method=es", "generations=2", "launcher=fleet",
                           "hydra.launcher.threads=3", f"hydra.sweep.dir={tmp_path / 'sweep'}"], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "stepped together (backend=auto, 3 novelty threads)" in proc.stdout + proc.stderr
