"""Checkpoints and the atomic writer: never unpickled, never half-written, never another config's."""

import os

import numpy as np
import pytest
import torch

from nsbench import checkpoint
from nsbench.checkpoint import CheckpointWriter


def test_corrupted_checkpoint_is_detected_and_never_unpickled(tmp_path):
    p = tmp_path / "checkpoint.pt"
    checkpoint.save(p, {"x": np.arange(3.0)})
    assert checkpoint.load(p)["x"].tolist() == [0.0, 1.0, 2.0]
    p.write_bytes(p.read_bytes()[:40])
    with pytest.raises(ValueError, match="checkpoint.pt: corrupted checkpoint"):
        checkpoint.load(p)

    class Evil:
        def __reduce__(self):
            return (os.system, ("echo pwned",))

    torch.save({"evil": Evil()}, p)
    with pytest.raises(ValueError, match="corrupted checkpoint"):
        checkpoint.load(p)  # weights_only=True refuses arbitrary objects


@pytest.mark.parametrize("writer", ["text", "checkpoint"])
def test_a_full_disk_leaves_the_previous_file_intact(tmp_path, monkeypatch, writer):
    """ENOSPC in the middle of a write (as on a full disk): the old file survives, no temp file."""
    import errno

    from nsbench.atomic import atomic_write_text

    target = tmp_path / ("run.json" if writer == "text" else "checkpoint.pt")
    write = (lambda v: atomic_write_text(target, v)) if writer == "text" else \
        (lambda v: checkpoint.save(target, {"v": v}))
    write("old")
    before = target.read_bytes()

    def full(*a, **k):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(OSError, match="No space left"):
        write("new")
    assert target.read_bytes() == before and [p.name for p in tmp_path.iterdir()] == [target.name]


class _Trainer:
    def __init__(self, x):
        self.x = x

    def state_dict(self):
        return {"x": np.asarray(self.x, dtype=np.float64)}

    def load_state_dict(self, state):
        self.x = state["x"].tolist()


class _Record:
    generation = 1


def test_a_checkpoint_resumes_only_the_config_it_was_written_for(tmp_path):
    CheckpointWriter(_Trainer([1.0, 2.0]), tmp_path, every=2, config_hash="aaaa").on_generation(_Record())
    other = _Trainer([0.0])
    assert not CheckpointWriter(other, tmp_path, every=2, config_hash="bbbb").resume() and other.x == [0.0]
    same = _Trainer([0.0])
    assert CheckpointWriter(same, tmp_path, every=2, config_hash="aaaa").resume() and same.x == [1.0, 2.0]


@pytest.mark.parametrize("umask", [0o022, 0o027, 0o002])
def test_atomic_files_get_the_mode_a_plain_open_would(tmp_path, umask):
    from nsbench.atomic import atomic_write_text

    old = os.umask(umask)
    try:
        atomic_write_text(tmp_path / "run.json", "{}")
        checkpoint.save(tmp_path / "checkpoint.pt", {"x": np.zeros(2)})
        (tmp_path / "plain.csv").write_text("a")
    finally:
        os.umask(old)
    want = (tmp_path / "plain.csv").stat().st_mode & 0o777
    assert want == 0o666 & ~umask
    for name in ("run.json", "checkpoint.pt"):
        assert (tmp_path / name).stat().st_mode & 0o777 == want, name
