"""Checkpoints and the atomic writer: never unpickled, never half-written, never another config's."""

import os
import warnings

import numpy as np
import pytest
import torch

from nsbench.run import checkpoint
from nsbench.run.checkpoint import CheckpointWriter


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
    with pytest.raises(ValueError, match=r"corrupted checkpoint \(UnpicklingError: "):
        checkpoint.load(p)  # weights_only=True refuses arbitrary objects; the message names why


def test_a_checkpoint_is_never_unpickled_whatever_the_environment_asks(tmp_path, monkeypatch):
    """TORCH_FORCE_NO_WEIGHTS_ONLY_LOAD turns torch.load's default to unpickling everything; an
    explicit weights_only=True holds against it (and on torch < 2.6, whose default was False)."""
    class Evil:
        def __reduce__(self):
            return (os.system, ("echo pwned",))

    p = tmp_path / "checkpoint.pt"
    torch.save({"evil": Evil()}, p)
    monkeypatch.setenv("TORCH_FORCE_NO_WEIGHTS_ONLY_LOAD", "1")
    with pytest.raises(ValueError, match=r"corrupted checkpoint \(UnpicklingError: "):
        checkpoint.load(p)


@pytest.mark.parametrize("writer", ["text", "checkpoint"])
def test_a_full_disk_leaves_the_previous_file_intact(tmp_path, monkeypatch, writer):
    """ENOSPC in the middle of a write (as on a full disk): the old file survives, no temp file."""
    import errno

    from nsbench.core.atomic import atomic_write_text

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
    from nsbench.core.atomic import atomic_write_text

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



@pytest.mark.parametrize("over", [
    {"method": "ns_knn", "es.obs_norm": "true", "novelty.zero_until_k": "true", "novelty.k": 10,
     "novelty.archive_size": 10},  # 14 seen by the checkpoint, 10 kept: only the count says k was passed
    {"method": "nsr_ae", "es.obs_norm": "true", "pressure.patience": 1},
    {"method": "ns_ae", "variant": "authors", "env": "inverted_pendulum"},
    {"method": "nsr_seq_ae", "pressure.patience": 1, "novelty.archive_size": 40},  # Hopper falls: masked points
    # 14 rows by the checkpoint into 10 slots: the ring buffer's head mid-way, and the AE's minibatch
    # indices pick rows by where they lie (a resume that laid them oldest first trained on others)
    {"method": "ns_ae", "novelty.archive_size": 10},
], ids=["knn-normaliser-zero_until_k", "ae-normaliser-pressure", "authors-variant", "seq_ae-pressure",
        "ae-wrapped-archive"])
def test_a_resume_restores_every_stateful_part(tmp_path, over):
    """Stop after 2 generations, checkpoint, build a fresh trainer from the config and resume: the
    rest of the run equals an unbroken one (the observation normaliser, the archive and its
    counts, the AE and its optimiser, the reward pressure, the ES and every RNG)."""
    from nsbench.core.metrics import TIMING
    from nsbench.run.build import make_trainer
    from tests.helpers import smoke_config

    cfg = smoke_config(generations=7, workers=1, **{"env": "hopper", **over})

    def strip(history):
        return [{k: v for k, v in h.items() if k not in TIMING} for h in history]

    whole = make_trainer(cfg).run()
    first = make_trainer(cfg)
    first.generations = 2
    first.run()
    checkpoint.save(tmp_path / "checkpoint.pt", first.state_dict())
    resumed = make_trainer(cfg)
    resumed.load_state_dict(checkpoint.load(tmp_path / "checkpoint.pt"))
    assert len(resumed.history) == 2
    np.testing.assert_equal(strip(resumed.run()), strip(whole))


def test_a_complete_run_discards_its_checkpoint(tmp_path):
    writer = CheckpointWriter(_Trainer([1.0]), tmp_path, every=2, config_hash="aaaa")
    writer.on_generation(_Record())
    assert writer.path.exists()
    writer.discard()
    assert not writer.path.exists()
    writer.discard()  # twice is fine: nothing left to remove


def test_a_checkpoint_is_written_every_k_generations_and_never_with_zero(tmp_path):
    written = []
    for every in (3, 0):
        writer = CheckpointWriter(_Trainer([1.0]), tmp_path, every=every, config_hash="aaaa")
        for g in range(6):
            record = _Record()
            record.generation = g
            writer.on_generation(record)
            if writer.path.exists():
                written.append((every, g))
                writer.path.unlink()  # so the next write is seen
    assert written == [(3, 2), (3, 5)]  # after generations 3 and 6; every=0: never
    assert not CheckpointWriter(_Trainer([0.0]), tmp_path, every=2, config_hash="aaaa").resume()


def _flip_array_bytes(path):
    """8 flipped bytes inside the data of the checkpoint's largest array (a bad sector, a bad copy)."""
    import zipfile

    with zipfile.ZipFile(path) as z:
        entry = max(z.infolist(), key=lambda i: i.file_size)
    raw = bytearray(path.read_bytes())
    name_len, extra_len = int.from_bytes(raw[entry.header_offset + 26:][:2], "little"), \
        int.from_bytes(raw[entry.header_offset + 28:][:2], "little")
    start = entry.header_offset + 30 + name_len + extra_len
    at = start + entry.file_size // 2
    raw[at:at + 8] = bytes(b ^ 0xFF for b in raw[at:at + 8])
    path.write_bytes(bytes(raw))
    return bytes(raw[start:start + entry.file_size])  # the entry's bytes as they now lie (stored, not compressed)


def test_flipped_bytes_in_array_data_are_caught_before_anything_loads(tmp_path):
    """numpy reads them silently (a resumed run would end on other numbers)."""
    import io

    p = tmp_path / "checkpoint.pt"
    checkpoint.save(p, {"x": np.arange(5000.0)})
    flipped = np.lib.format.read_array(io.BytesIO(_flip_array_bytes(p)))
    assert flipped.shape == (5000,) and not np.array_equal(flipped, np.arange(5000.0))
    with pytest.raises(ValueError, match=r"checkpoint.pt: corrupted checkpoint \(the CRC-32 of its entry arrays/0.npy"):
        checkpoint.load(p)


def test_a_damaged_checkpoint_falls_back_on_the_one_before_naming_both(tmp_path, caplog):
    writer = CheckpointWriter(_Trainer([1.0] * 4000), tmp_path, every=1, config_hash="aaaa")
    writer.save_now()
    writer.trainer.x = [2.0] * 4000
    writer.save_now()
    assert checkpoint.load(tmp_path / checkpoint.PREVIOUS_FILE)["x"][0] == 1.0  # the one before is kept
    _flip_array_bytes(tmp_path / "checkpoint.pt")
    back = _Trainer([0.0])
    with caplog.at_level("WARNING", logger="nsbench"):
        assert CheckpointWriter(back, tmp_path, every=1, config_hash="aaaa").resume()
    assert back.x == [1.0] * 4000
    (said,) = [r.getMessage() for r in caplog.records]
    assert "checkpoint.pt: corrupted checkpoint" in said and "resuming from checkpoint.prev.pt" in said
    again = CheckpointWriter(back, tmp_path, every=1, config_hash="aaaa")
    back.x = [3.0] * 4000
    again.save_now()  # the good one it resumed from stays the one before, never the damaged one
    assert checkpoint.load(tmp_path / checkpoint.PREVIOUS_FILE)["x"][0] == 1.0
    again.discard()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["checkpoint.pt.damaged"]  # kept, loaded by nothing


def test_a_run_none_of_whose_checkpoints_loads_is_marked_failed_saying_what_to_delete(tmp_path):
    import json

    from nsbench.run import runner
    from tests.helpers import CrashAt, smoke_config

    cfg = smoke_config(env="inverted_pendulum", method="es", generations=5, checkpoint_every=1)
    with pytest.raises(RuntimeError, match="went away"):
        runner.run(cfg, tmp_path, extra_callbacks=[CrashAt(2)])
    for name in ("checkpoint.pt", checkpoint.PREVIOUS_FILE):
        (tmp_path / name).write_bytes((tmp_path / name).read_bytes()[:100])  # both cut short
    with pytest.raises(checkpoint.DamagedCheckpoint) as err:
        runner.run(cfg, tmp_path)
    assert "\n" not in str(err.value)
    assert "delete checkpoint.pt and checkpoint.prev.pt to compute the run again from generation 0 (3 generations" \
        in str(err.value)
    info = json.loads((tmp_path / "run.json").read_text())
    assert info["status"] == "failed" and info["error"] == str(err.value)


def test_a_run_whose_last_checkpoint_is_damaged_resumes_from_the_one_before_and_ends_as_an_unbroken_run(tmp_path):
    import pandas as pd

    from nsbench.core.metrics import TIMING
    from nsbench.run import runner
    from tests.helpers import CrashAt, smoke_config

    cfg = smoke_config(env="inverted_pendulum", method="nsr_knn", generations=6, checkpoint_every=1)
    runner.run(cfg, tmp_path / "whole")
    with pytest.raises(RuntimeError):
        runner.run(cfg, tmp_path / "broken", extra_callbacks=[CrashAt(3)])
    _flip_array_bytes(tmp_path / "broken" / "checkpoint.pt")
    assert runner.run(cfg, tmp_path / "broken")["status"] == "complete"
    a, b = (pd.read_csv(tmp_path / d / "metrics.csv").drop(columns=list(TIMING)) for d in ("whole", "broken"))
    pd.testing.assert_frame_equal(a, b)
    assert [p.name for p in (tmp_path / "broken").glob("checkpoint*")] == ["checkpoint.pt.damaged"]


def test_a_state_a_checkpoint_cannot_hold_is_refused_and_the_last_checkpoint_stays(tmp_path):
    """Only data goes in (so only data comes out): an object, or a dict keyed otherwise than by
    str or int, is a TypeError before the file is replaced."""
    checkpoint.save(tmp_path / "checkpoint.pt", {"x": np.zeros(2)})
    for bad in ({"x": object()}, {"x": {(1, 2): 3.0}}, {"x": np.array([object()])}):
        with pytest.raises((TypeError, ValueError)):
            checkpoint.save(tmp_path / "checkpoint.pt", bad)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["checkpoint.pt"]  # the last one intact, no temp file
    assert checkpoint.load(tmp_path / "checkpoint.pt")["x"].tolist() == [0.0, 0.0]


def test_a_state_comes_back_with_its_types_and_bits(tmp_path):
    """What a trainer's state holds, bit for bit and of the same types: tensors come back as tensors
    (writable: Adam updates them in place), numpy scalars as numpy scalars, int keys as ints."""
    state = {"t": torch.tensor([[1.5, -0.0], [float("nan"), 2.0]]), "step": torch.tensor(3.0),
             "gen": torch.Generator().manual_seed(7).get_state(), "a": np.arange(6, dtype=np.float32).reshape(2, 3).T,
             "f64": np.float64(0.1), "i64": np.int64(-5), "nan": float("nan"), "inf": -float("inf"),
             "big": 2**100, "by_index": {0: {"exp_avg": torch.ones(2)}, 1: None}, "pair": (0.9, 0.999),
             "rows": [{"w": 1.0, "name": "x", "ok": True}], "empty": np.zeros((0, 4))}
    checkpoint.save(tmp_path / "checkpoint.pt", state)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # torch.from_numpy warns of a read-only array: Adam would write into it
        back = checkpoint.load(tmp_path / "checkpoint.pt")
    assert list(back) == list(state) and list(back["by_index"]) == [0, 1] and back["pair"] == (0.9, 0.999)
    for k in ("t", "step", "gen"):
        assert type(back[k]) is torch.Tensor and back[k].dtype == state[k].dtype
        assert back[k].numpy().tobytes() == state[k].numpy().tobytes() and back[k].shape == state[k].shape
    back["by_index"][0]["exp_avg"].mul_(2.0)
    assert back["by_index"][0]["exp_avg"].tolist() == [2.0, 2.0]
    assert type(back["f64"]) is np.float64 and back["f64"] == 0.1 and type(back["i64"]) is np.int64
    assert np.isnan(back["nan"]) and back["inf"] == -float("inf") and back["big"] == 2**100
    np.testing.assert_array_equal(back["a"], state["a"])
    assert back["a"].dtype == np.float32 and back["a"].flags.writeable and back["empty"].dtype == np.float64
    assert back["rows"] == state["rows"] and back["rows"][0]["ok"] is True and back["empty"].shape == (0, 4)


def _legacy_save(path, state):
    """A checkpoint as nsbench wrote them before 2026-12-25: torch.save, numpy arrays as tensors."""
    def to_torch(x):
        if isinstance(x, np.ndarray):
            return torch.from_numpy(np.ascontiguousarray(x))
        if isinstance(x, dict):
            return {k: to_torch(v) for k, v in x.items()}
        if isinstance(x, (list, tuple)):
            return type(x)(to_torch(v) for v in x)
        return x

    torch.save(to_torch(state), path)


@pytest.mark.parametrize("method", ["nsr_knn", "ns_ae"])
def test_a_checkpoint_in_torchs_format_written_before_2026_12_25_still_resumes_as_an_unbroken_run(tmp_path, method):
    from nsbench.core.metrics import TIMING
    from nsbench.run.build import make_trainer
    from tests.helpers import smoke_config

    cfg = smoke_config(generations=5, workers=1, env="hopper", method=method, **{"novelty.archive_size": 10})
    strip = lambda history: [{k: v for k, v in h.items() if k not in TIMING} for h in history]  # noqa: E731
    whole = make_trainer(cfg).run()
    first = make_trainer(cfg)
    first.generations = 2
    first.run()
    _legacy_save(tmp_path / "checkpoint.pt", {"config_hash": "aaaa", **first.state_dict()})
    resumed = make_trainer(cfg)
    assert CheckpointWriter(resumed, tmp_path, every=1, config_hash="aaaa").resume()
    np.testing.assert_equal(strip(resumed.run()), strip(whole))


@pytest.mark.parametrize("offset", [8, 10], ids=["encrypted-flag", "compression-method"])
def test_a_flipped_field_of_the_zip_directory_is_a_corrupted_checkpoint_and_the_one_before_resumes(tmp_path, offset):
    """Not every damage is in the data the CRC-32s cover: a bit set in an entry's central-directory
    flags (encrypted) or method makes the zip reader raise RuntimeError or NotImplementedError."""
    writer = CheckpointWriter(_Trainer([1.0] * 10), tmp_path, every=1, config_hash="aaaa")
    writer.save_now()
    writer.trainer.x = [2.0] * 10
    writer.save_now()
    raw = bytearray((tmp_path / "checkpoint.pt").read_bytes())
    raw[raw.index(b"PK\x01\x02") + offset] |= 0x01
    (tmp_path / "checkpoint.pt").write_bytes(bytes(raw))
    with pytest.raises(ValueError, match=r"checkpoint.pt: corrupted checkpoint \((RuntimeError|NotImplementedError)"):
        checkpoint.load(tmp_path / "checkpoint.pt")
    back = _Trainer([0.0])
    assert CheckpointWriter(back, tmp_path, every=1, config_hash="aaaa").resume() and back.x == [1.0] * 10
