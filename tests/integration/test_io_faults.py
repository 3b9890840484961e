"""I/O faults while a run writes: never a hang, one line naming the file and what to do, the last
intact checkpoint kept, and a recording that fails costs the recording only. A small tmpfs plays
the full disk (mounting one needs root, as CI has)."""

import os
import subprocess

import pytest

from tests.helpers import run_cli


@pytest.fixture
def small_disk(tmp_path):
    if os.geteuid() != 0:
        pytest.skip("mounting a small tmpfs (the full disk) needs root")
    mount = tmp_path / "disk"
    mount.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=300k", "tmpfs", str(mount)], capture_output=True,
                          text=True)
    if done.returncode != 0:
        pytest.skip(f"this machine cannot mount a tmpfs ({done.stderr.strip()})")
    yield mount
    subprocess.run(["umount", str(mount)], check=False)


def test_a_disk_that_fills_at_the_end_of_a_recorded_run_is_one_line_and_never_hangs(small_disk):
    """A smoke run's recording fills the 300 kB disk while it is flushed (once, rerun's flush then
    waited forever), and run.json cannot be written after it."""
    run = small_disk / "run"
    proc = run_cli("budget=smoke", "env=inverted_pendulum", "plot=false", "rerun=save", "rerun.flush_seconds=5",
                   f"hydra.run.dir={run}", check=False, timeout=120)
    assert proc.returncode == 1, proc.stderr[-2000:]
    assert "Traceback" not in proc.stderr and "During handling" not in proc.stderr
    (line,) = [x for x in proc.stderr.splitlines() if x.startswith("nsbench: error:")]
    assert line.startswith("nsbench: error: No space left on device: ") and str(run) in line
    assert "free space" in line and "the same command" in line
    assert not list(run.glob(".*.tmp"))  # no half-written file left behind


def test_a_recording_that_cannot_be_written_costs_the_recording_not_the_run(tmp_path, monkeypatch):
    import json

    import rerun as rr

    from nsbench.run import runner
    from tests.helpers import smoke_config

    def broken(self, timeout_sec=1e38):
        raise RuntimeError("File-writer thread shut down prematurely")

    monkeypatch.setattr(rr.RecordingStream, "flush", broken)
    cfg = smoke_config(env="inverted_pendulum", method="es")
    cfg["rerun"]["mode"] = "save"
    info = runner.run(cfg, tmp_path)
    assert info["status"] == "complete"
    assert json.loads((tmp_path / "run.json").read_text())["recording"] == \
        "incomplete (RuntimeError: File-writer thread shut down prematurely)"


def test_error_txt_is_removed_once_the_run_completes(tmp_path):
    args = ["budget=smoke", "env=inverted_pendulum", "rerun=off", "plot=false", f"hydra.run.dir={tmp_path}"]
    failed = run_cli(*args, "env.max_episode_steps=-5", check=False)  # a config error leaves nothing
    assert failed.returncode == 2 and not tmp_path.exists()
    tmp_path.mkdir()
    (tmp_path / "error.txt").write_text("Traceback (an earlier piece's failure)")
    run_cli(*args)
    assert not (tmp_path / "error.txt").exists()
