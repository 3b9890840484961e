"""Sweeps on real engines: a one-node SLURM (scripts/engines.sh slurm-up, this machine; CI brings it
up) and Ray (a cluster the test starts, or the launcher's own): the same numbers as
launcher=basic, and faults a cluster brings (requeue, cancel, preemption, a dead worker) that end,
after at most a relaunch, where an unbroken sweep ends. The SLURM tests skip where no SLURM is up."""

import importlib.util
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from tests.helpers import ROOT, SMOKE_SWEEP, run_cli, sweep_metrics


def _slurm_down() -> str | None:
    if importlib.util.find_spec("hydra_plugins.hydra_submitit_launcher") is None:
        return "hydra-submitit-launcher not installed (pip install -e '.[slurm]')"
    try:
        ping = subprocess.run(["scontrol", "ping"], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return "no SLURM here (scontrol not found): scripts/engines.sh slurm-up, as root, brings one up"
    if "UP" not in ping.stdout:
        return "no SLURM controller answers: scripts/engines.sh slurm-up, as root, brings one up"
    return None


slurm = pytest.mark.skipif(_slurm_down() is not None, reason=str(_slurm_down()))
ray_installed = pytest.mark.skipif(importlib.util.find_spec("hydra_plugins.hydra_ray_launcher") is None,
                                   reason="hydra-ray-launcher not installed (make installs it)")

# two points long enough to be caught mid-run (a checkpoint every 2 generations)
LONG = ["-m", "env=half_cheetah", "method=es,nsr_knn", "seed=0", "budget=smoke", "rerun=off", "quiet=true",
        "generations=60", "checkpoint_every=2", "es.population=20"]
NAMES = [f"env=half_cheetah,es.population=20,generations=60,method={m},seed=0" for m in ("es", "nsr_knn")]
# LONG's first point alone: the Ray test kills one worker, and a second point beside it only competed
# for the two cores (the suite's longest test, ~400 s under load)
FIRST = [a if not a.startswith("method=") else "method=es" for a in LONG]


# what the engines must reproduce: the basic launcher's sweeps, run once for the module (three tests
# compare with LONG's, two with the smoke sweep's; each is deterministic)
@pytest.fixture(scope="module")
def basic_long(tmp_path_factory):
    return sweep_metrics(tmp_path_factory.mktemp("base_long"), "basic", *LONG)


@pytest.fixture(scope="module")
def basic_smoke(tmp_path_factory):
    return sweep_metrics(tmp_path_factory.mktemp("base_smoke"), "basic")


@slurm
def test_a_slurm_sweep_matches_the_basic_launcher_bit_for_bit(tmp_path, basic_smoke):
    base, slurm = basic_smoke, sweep_metrics(tmp_path, "slurm")
    assert len(base) == 4 * 3 and slurm["status"].eq("complete").all()
    pd.testing.assert_frame_equal(base, slurm, check_like=True)


@slurm
def test_a_relaunch_of_a_finished_slurm_sweep_submits_no_job(tmp_path):
    d = tmp_path / "sweep"
    run_cli(*LONG[:2], "method=es", "seed=0", "budget=smoke", "rerun=off", "quiet=true", "launcher=slurm",
            f"hydra.sweep.dir={d}")
    jobs = sorted(p.name for p in (d / ".submitit").iterdir())
    again = run_cli(*LONG[:2], "method=es", "seed=0", "budget=smoke", "rerun=off", "quiet=true", "launcher=slurm",
                    f"hydra.sweep.dir={d}")
    assert "1 of 1 grid points already complete: no job submitted" in again.stdout + again.stderr
    assert sorted(p.name for p in (d / ".submitit").iterdir()) == jobs  # no new job's folder


@slurm
def test_resources_no_node_has_are_refused_before_anything_is_written(tmp_path):
    d = tmp_path / "sweep"
    proc = run_cli("-m", "budget=smoke", "method=es", "launcher=slurm", "hydra.launcher.cpus_per_task=4096",
                   f"hydra.sweep.dir={d}", check=False)
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert proc.stderr.strip().splitlines()[-1].startswith(
        "nsbench: error: hydra.launcher.cpus_per_task=4096: no node of the default partition has that many CPUs")
    assert not d.exists()  # no sweep folder, no launches.jsonl, nothing submitted


def _launch(d: Path, launcher: str = "slurm", *more, sweep=LONG) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "nsbench", *sweep, f"launcher={launcher}", *more,
                             f"hydra.sweep.dir={d}"], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)


def _wait(what, done, timeout=240.0):
    deadline = time.time() + timeout
    while not done():
        assert time.time() < deadline, f"waited {timeout:.0f} s for {what}"
        time.sleep(0.05)


def _jobs(d: Path) -> dict[str, str]:
    """{run folder name: SLURM job id} of a sweep's array tasks (the grid's order: array index)."""
    def ids():
        found = [p.name for p in (d / ".submitit").glob("*_*") if re.fullmatch(r"\d+_\d+", p.name)]
        return sorted(found, key=lambda j: int(j.split("_")[1]))

    _wait("the array's tasks", lambda: len(ids()) >= 2)
    return dict(zip(NAMES, ids()))


def _ends_resumed_once_as_basic(tmp_path, proc, run_dir: Path, launcher: str, base: pd.DataFrame,
                                sweep=LONG) -> None:
    """The sweep's driver ends well, the run was resumed once (two pieces), and the sweep's metrics
    are the basic launcher's (its rows of the points `sweep` has)."""
    said, _ = proc.communicate(timeout=600)
    assert proc.returncode == 0, said[-3000:]
    info = json.loads((run_dir / "run.json").read_text())
    assert info["status"] == "complete" and len(info["pieces"]) == 2, info["pieces"]
    got = sweep_metrics(tmp_path, launcher, *sweep)
    base = base[base["point"].isin(set(got["point"]))].reset_index(drop=True)
    others = sorted(set(base.columns) - set(got.columns))  # the other points' own metrics, empty in these rows
    assert len(base) and base[others].isna().all().all(), others
    pd.testing.assert_frame_equal(base.drop(columns=others), got, check_like=True)


def _status(run_dir: Path) -> str | None:
    try:
        return json.loads((run_dir / "run.json").read_text())["status"]
    except (OSError, ValueError, KeyError):
        return None


@slurm
def test_a_requeued_and_a_cancelled_job_end_bit_identical_after_one_relaunch(tmp_path, basic_long):
    """`scontrol requeue` mid-run: the job runs again and resumes its run from the checkpoint;
    `scancel` mid-run: the run stops checkpointed, the sweep's driver reports the cancelled job,
    and the same command resumes it. Both end where the basic launcher's sweep ends."""
    base = basic_long
    d = tmp_path / "slurm"
    proc = _launch(d)
    jobs = _jobs(d)
    for name in jobs:
        _wait(f"{name}'s first checkpoint", lambda: (d / name / "checkpoint.pt").exists())
    (requeued, rid), (cancelled, cid) = jobs.items()
    subprocess.run(["scontrol", "requeue", rid], check=True)
    subprocess.run(["scancel", cid], check=True)
    said, _ = proc.communicate(timeout=600)
    # the driver names the job that ended early (sacct says CANCELLED, or FAILED where the run's
    # own exit 143 after its checkpoint came first: a race of SLURM's, both seen)
    assert proc.returncode != 0 and cid in said, said[-3000:]
    assert _status(d / requeued) == "complete" and _status(d / cancelled) == "interrupted"
    run_cli(*LONG, "launcher=slurm", f"hydra.sweep.dir={d}")
    for name in jobs:
        info = json.loads((d / name / "run.json").read_text())
        assert info["status"] == "complete" and len(info["pieces"]) > 1, (name, info["pieces"])  # resumed
    pd.testing.assert_frame_equal(base, sweep_metrics(tmp_path, "slurm", *LONG), check_like=True)


@slurm
def test_a_preemption_signal_ends_in_a_checkpoint_an_interrupted_run_and_a_requeued_job_that_resumes(tmp_path,
                                                                                                   basic_long):
    """submitit's USR2 (preemption, or the time limit near): once raised SystemExit mid-generation
    and left run.json 'failed'. Now the run stops after its generation, checkpointed and
    'interrupted', submitit requeues the job, and the requeued job resumes the run to the end."""
    d = tmp_path / "slurm"
    proc = _launch(d)
    name, job = next(iter(_jobs(d).items()))
    _wait("a checkpoint", lambda: (d / name / "checkpoint.pt").exists())
    subprocess.run(["scancel", "--signal=USR2", job], check=True)
    seen = set()
    _wait("the run's interruption", lambda: seen.add(_status(d / name)) or "interrupted" in seen or "failed" in seen)
    assert "failed" not in seen, seen
    _ends_resumed_once_as_basic(tmp_path, proc, d / name, "slurm", basic_long)


def test_engines_down_stops_exactly_the_recorded_pids_and_removes_stale_pid_files(tmp_path):
    """slurm-down stops the daemon a pid file names; a pid file whose process is gone, or whose
    PID now belongs to another program, is removed and that program left alone."""
    import shutil

    daemon = tmp_path / "bin" / "slurmd"  # a process whose name is slurmd's
    daemon.parent.mkdir()
    shutil.copy(shutil.which("sleep"), daemon)
    live = subprocess.Popen([str(daemon), "600"])
    dead = subprocess.Popen(["true"])
    dead.wait()
    other = subprocess.Popen(["sleep", "600"])  # got the PID slurmdbd once had
    (tmp_path / "slurm").mkdir()
    (tmp_path / "slurmd.pid").write_text(f"{live.pid}\n")
    (tmp_path / "slurm" / "slurmctld.pid").write_text(f"{dead.pid}\n")
    (tmp_path / "slurm" / "slurmdbd.pid").write_text(f"{other.pid}\n")
    try:
        out = subprocess.run([str(ROOT / "scripts" / "engines.sh"), "slurm-down"], capture_output=True, text=True,
                             timeout=60, env={**os.environ, "ENGINES_DIR": str(tmp_path)})
        assert out.returncode == 0, out.stderr
        assert live.wait(timeout=30) is not None and other.poll() is None
        assert f"slurmd (pid {live.pid}) stopped" in out.stderr
        assert "slurmctld: stale pid file removed" in out.stderr and "slurmdbd: stale pid file removed" in out.stderr
        assert not list(tmp_path.rglob("*.pid"))
    finally:
        other.kill()
        live.kill()


def test_engines_names_what_it_does_on_a_wrong_command():
    out = subprocess.run([str(ROOT / "scripts" / "engines.sh"), "slurm-upp"], capture_output=True, text=True)
    assert out.returncode == 1
    assert out.stderr.strip() == ("engines: error: usage: scripts/engines.sh slurm-up|slurm-down|ray-up|ray-down|status "
                                  "(got 'slurm-upp')")


@pytest.fixture
def ray_cluster():
    """A running one-node Ray cluster on loopback (scripts/engines.sh ray-up), its address; the
    launcher connects to it. ray-down leaves none of its processes."""
    import socket
    import tempfile

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    where = tempfile.mkdtemp(prefix="engines", dir="/tmp")  # Ray's sockets want a short path
    env = {**os.environ, "ENGINES_DIR": where, "RAY_PORT": str(port), "RAY": str(Path(sys.executable).with_name("ray"))}
    script = str(ROOT / "scripts" / "engines.sh")
    subprocess.run([script, "ray-up"], env=env, check=True, timeout=180)
    session = int((Path(where) / "ray.pid").read_text())
    try:
        yield f"127.0.0.1:{port}"
    finally:
        down = subprocess.run([script, "ray-down"], env=env, capture_output=True, text=True, timeout=180)
    assert down.returncode == 0 and f"Ray (session {session}) stopped" in down.stderr, down.stderr
    left = subprocess.run(["pgrep", "-s", str(session)], capture_output=True, text=True).stdout.split()
    assert not left, f"processes of the Ray session left: {left}"


@ray_installed
def test_a_ray_sweep_on_a_running_cluster_matches_the_basic_launcher(tmp_path, ray_cluster, basic_smoke):
    """hydra.launcher.ray.init.address=HOST:PORT, the documented recipe: it failed with
    "object_store_memory must not be provided" (the launcher's own default of it)."""
    base = basic_smoke
    on_cluster = sweep_metrics(tmp_path, "ray", *SMOKE_SWEEP, f"hydra.launcher.ray.init.address={ray_cluster}")
    assert on_cluster["status"].eq("complete").all()
    pd.testing.assert_frame_equal(base, on_cluster, check_like=True)


@ray_installed
def test_a_killed_ray_worker_is_retried_and_resumes_its_run_from_the_checkpoint(tmp_path, basic_long):
    """SIGKILL of the Ray worker running a point: Ray retries the task in another worker, which
    resumes the run from its checkpoint; the sweep ends where the basic launcher's ends."""
    import os
    import signal

    d = tmp_path / "ray"
    proc = _launch(d, "ray", sweep=FIRST)
    name = NAMES[0]
    _wait("a checkpoint", lambda: (d / name / "checkpoint.pt").exists())
    os.kill(int((d / name / ".lock").read_text()), signal.SIGKILL)
    _ends_resumed_once_as_basic(tmp_path, proc, d / name, "ray", basic_long, sweep=FIRST)
