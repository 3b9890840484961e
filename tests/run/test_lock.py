"""One owner per run folder (nsbench/run/lock.py): a finished run leaves no .lock, and removing it
never lets two processes own one folder."""

import os

import pytest

from nsbench.run import lock
from nsbench.run.lock import RunLock, RunLocked, is_held


def test_a_released_lock_leaves_no_file_and_the_folder_can_be_taken_again(tmp_path):
    with RunLock(tmp_path):
        assert is_held(tmp_path) and (tmp_path / ".lock").read_text() == f"{os.getpid()}\n"
        with pytest.raises(RunLocked, match=f"pid {os.getpid()}"):
            RunLock(tmp_path).acquire()
    assert not (tmp_path / ".lock").exists() and not is_held(tmp_path)
    with RunLock(tmp_path):
        assert is_held(tmp_path)


def test_a_lock_taken_on_a_file_its_owner_just_removed_is_dropped_for_the_folders_new_one(tmp_path, monkeypatch):
    """B opened .lock while A ran; A finished (removed it, then unlocked); B's flock then succeeds on
    a file no longer in the folder. B must lock the folder's file instead, or a third process C
    creating a new .lock would own the folder beside B."""
    first = RunLock(tmp_path).acquire()
    stale = os.open(tmp_path / ".lock", os.O_RDWR)  # B's open, before A's release
    first.release()
    opened = []
    real_open = os.open

    def open_stale_first(path, flags, mode=0o777):
        opened.append(path)
        return stale if len(opened) == 1 else real_open(path, flags, mode)

    monkeypatch.setattr(lock.os, "open", open_stale_first)
    b = RunLock(tmp_path).acquire()
    monkeypatch.undo()
    assert len(opened) == 2  # the stale file locked, seen to be gone, the folder's new one locked
    assert lock._is_the_file(b.fd, tmp_path / ".lock")
    with pytest.raises(RunLocked):  # C
        RunLock(tmp_path).acquire()
    b.release()
    with pytest.raises(OSError):
        os.fstat(stale)  # closed by B's retry
