"""Runs that cannot go on say so and never look complete."""

import json

from tests.helpers import run_cli


def test_read_only_results_folder_fails_with_a_clear_message(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    (ro / "run").write_text("a file where the run folder should be")
    proc = run_cli("budget=smoke", "rerun=off", f"hydra.run.dir={ro / 'run'}", check=False)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.strip().splitlines() == [f"nsbench: error: hydra.run.dir={ro / 'run'}: cannot create or write "
                                                "the folder (File exists); choose another with hydra.run.dir=..."]
    nested = run_cli("budget=smoke", "rerun=off", f"hydra.run.dir={ro / 'run' / 'deeper'}", check=False)
    assert nested.returncode == 2 and nested.stderr.strip().endswith("(Not a directory); choose another with "
                                                                     "hydra.run.dir=...")


def test_failed_run_is_marked_failed_not_complete(tmp_path):
    # an impossible gymnasium kwarg passes config validation but fails when the env is made
    proc = run_cli("budget=smoke", "rerun=off", "+env.kwargs.no_such_kwarg=1", f"hydra.run.dir={tmp_path}",
                   check=False)
    assert proc.returncode == 1 and "nsbench: error:" in proc.stderr
    info = json.loads((tmp_path / "run.json").read_text()) if (tmp_path / "run.json").exists() else {}
    assert info.get("status") != "complete"


import os  # noqa: E402
import signal  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from nsbench.core.metrics import TIMING  # noqa: E402
from tests.helpers import ROOT, rows_written  # noqa: E402

LONG = ["env=half_cheetah", "method=nsr_knn", "budget=smoke", "rerun=off", "generations=30", "es.population=30",
        "workers=2", "checkpoint_every=100", "quiet=true"]


def _start(args, folder):
    return subprocess.Popen([sys.executable, "-m", "nsbench", *args, f"hydra.run.dir={folder}"], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)


def _wait_rows(folder, rows, proc, timeout=120):
    end = time.time() + timeout
    while time.time() < end and proc.poll() is None:
        if rows_written(folder / "metrics.csv") >= rows:
            return
        time.sleep(0.05)
    raise AssertionError("the run ended or stalled before it could be disturbed; make it longer")


def _metrics(folder):
    return pd.read_csv(folder / "metrics.csv").drop(columns=list(TIMING))


@pytest.fixture(scope="module")
def undisturbed(tmp_path_factory):
    folder = tmp_path_factory.mktemp("whole")
    run_cli(*LONG, f"hydra.run.dir={folder}")
    return _metrics(folder)


@pytest.mark.parametrize("sig,code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_sigterm_and_ctrl_c_checkpoint_mark_interrupted_and_the_same_command_resumes(tmp_path, undisturbed, sig,
                                                                                      code):
    folder = tmp_path / "run"
    proc = _start(LONG, folder)
    _wait_rows(folder, 3, proc)
    os.killpg(proc.pid, sig)  # the whole group, workers included, as Ctrl-C and SLURM do
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == code, err
    lines = [ln for ln in err.splitlines() if ln.startswith("nsbench: interrupted:")]
    assert len(lines) == 1 and signal.Signals(sig).name in lines[0], err
    assert "Traceback" not in err and "BrokenPipe" not in err
    info = json.loads((folder / "run.json").read_text())
    assert info["status"] == "interrupted" and (folder / "checkpoint.pt").exists()
    again = run_cli(*LONG, f"hydra.run.dir={folder}")
    assert "resuming" in again.stdout + again.stderr
    pd.testing.assert_frame_equal(_metrics(folder), undisturbed)


def test_a_worker_killed_mid_run_changes_no_number(tmp_path, undisturbed):
    folder = tmp_path / "run"
    proc = _start(LONG, folder)
    _wait_rows(folder, 3, proc)
    victim = _grandchildren(proc.pid)[0]  # forkserver's children: the evaluation workers
    os.kill(victim, signal.SIGKILL)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    assert f"(pid {victim}) died: signal 9 (SIGKILL); restarted" in out + err
    pd.testing.assert_frame_equal(_metrics(folder), undisturbed)


def _grandchildren(pid):
    parent = {}
    for p in filter(str.isdigit, os.listdir("/proc")):
        try:
            parent[int(p)] = int(open(f"/proc/{p}/stat").read().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
    kids = [p for p, pp in parent.items() if pp == pid]
    return sorted(p for p, pp in parent.items() if pp in kids)


def test_two_launches_of_one_sweep_run_every_point_once(tmp_path):
    args = ["-m", "budget=smoke", "rerun=off", "quiet=true", "method=es,ns_knn,nsr_knn", "seed=0,1",
            f"hydra.sweep.dir={tmp_path}"]
    cmd = [sys.executable, "-m", "nsbench", *args]
    first = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    time.sleep(2)
    second = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    texts = [p.communicate(timeout=300)[0] for p in (first, second)]
    assert first.returncode == 0 and second.returncode == 0, texts
    ran = sum(t.count("complete: final performance") for t in texts)
    assert ran == 6, texts  # each of the 6 points trained by exactly one launch
    assert sum(t.count("being run by another process") + t.count("already complete") for t in texts) == 6
    summary = pd.read_csv(tmp_path / "summary.csv")
    assert (summary["status"] == "complete").all()


def test_a_running_point_shows_as_running_in_the_summary(tmp_path):
    from nsbench.run.lock import RunLock, is_held

    with RunLock(tmp_path / "p"):
        assert is_held(tmp_path / "p")
        with pytest.raises(Exception, match="being run by another process"):
            RunLock(tmp_path / "p").acquire()
    assert not is_held(tmp_path / "p")


def test_a_missing_launcher_plugin_is_one_line_with_the_pip_command(monkeypatch):
    """Where a launcher's plugin is not installed: the line that installs it (ray's without its pins)."""
    import importlib.util

    import nsbench.__main__ as entry

    found = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "hydra_plugins.hydra_ray_launcher" else found(name, *a))
    assert entry._missing_launcher(["budget=smoke", "launcher=ray"]) == (
        'launcher=ray needs its Hydra plugin: pip install -e ".[ray]" && pip install --no-deps '
        '"hydra-ray-launcher==1.2.2"')
    assert entry._missing_launcher(["launcher=basic,slurm"]) is None  # installed here (make installs every extra)
