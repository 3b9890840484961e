"""Checkpoints: the trainer's full state, written atomically, verified and loaded without unpickling code.

numpy arrays are stored as torch tensors so `torch.load(weights_only=True)` can read the file. A
torch checkpoint is a zip archive whose entries carry CRC-32s: every load checks them first (so
flipped bytes in tensor data are an error, not a resumed run on other numbers), and the checkpoint
before the last is kept (checkpoint.prev.pt) to fall back on when the last one is damaged.
"""

from __future__ import annotations

import errno
import logging
import os
import zipfile
from pathlib import Path

import numpy as np
import torch

from nsbench.core.atomic import atomic_write
from nsbench.results.run_folder import CHECKPOINT_FILE, PREVIOUS_FILE

log = logging.getLogger("nsbench")


class DamagedCheckpoint(ValueError):
    """No checkpoint of the run loads; the message says what to delete and what that recomputes."""


def _to_torch(x):
    if isinstance(x, np.ndarray):
        return torch.from_numpy(np.ascontiguousarray(x))
    if isinstance(x, dict):
        return {k: _to_torch(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return type(x)(_to_torch(v) for v in x)
    return x


def save(path: Path, state: dict) -> None:
    """The new checkpoint replaces the last, which is kept as checkpoint.prev.pt."""
    path = Path(path)

    def write(tmp):
        try:
            torch.save(_to_torch(state), tmp)
        except RuntimeError as exc:  # torch's writer says "file write failed" where the OS said why
            full = os.statvfs(tmp).f_bavail == 0
            raise OSError(errno.ENOSPC if full else errno.EIO, os.strerror(errno.ENOSPC) if full else
                          f"the checkpoint could not be written ({str(exc).splitlines()[0]})", str(path)) from exc

    atomic_write(path, write, keep_previous=path.with_name(PREVIOUS_FILE))


def load(path: Path) -> dict:
    path = Path(path)
    try:
        with zipfile.ZipFile(path) as archive:
            bad = archive.testzip()
    except (OSError, zipfile.BadZipFile, EOFError) as exc:
        raise ValueError(f"{path}: corrupted checkpoint ({type(exc).__name__}: {exc})") from exc
    if bad is not None:
        raise ValueError(f"{path}: corrupted checkpoint (the CRC-32 of its entry {bad} does not match its bytes)")
    try:
        return torch.load(path, weights_only=True)
    except Exception as exc:  # bad pickle opcode, forbidden global
        raise ValueError(f"{path}: corrupted checkpoint ({type(exc).__name__}: {exc})") from exc


class CheckpointWriter:
    """Callback: the trainer's full state every `every` generations (0: never), tagged with the
    run's config hash so a checkpoint of another config is never resumed."""

    def __init__(self, trainer, run_dir: Path, every: int, config_hash: str):
        self.trainer, self.path, self.every = trainer, Path(run_dir) / CHECKPOINT_FILE, every
        self.config_hash = config_hash

    def on_generation(self, record) -> None:
        if self.every and (record.generation + 1) % self.every == 0:
            self.save_now()

    def save_now(self) -> None:
        save(self.path, {"config_hash": self.config_hash, **self.trainer.state_dict()})

    def resume(self) -> bool:
        """Load the trainer's state from this run's checkpoint if there is one of this config; a damaged
        one falls back on the one before it (named, with a warning); DamagedCheckpoint if none loads."""
        tried = [p for p in (self.path, self.path.with_name(PREVIOUS_FILE)) if p.exists()]
        damage = []
        for p in tried:
            try:
                state = load(p)
            except ValueError as exc:
                damage.append(str(exc))
                continue
            if damage:  # set aside, so the next save keeps this good one as the one before
                self.path.replace(self.path.with_name(f"{CHECKPOINT_FILE}.damaged"))
                log.warning(f"{damage[0]}; resuming from {p.name}, the checkpoint before it (the damaged one is kept "
                            f"as {CHECKPOINT_FILE}.damaged)")
            if state.get("config_hash") != self.config_hash:
                return False
            self.trainer.load_state_dict(state)
            return True
        if damage:
            names = " and ".join(p.name for p in tried)
            raise DamagedCheckpoint(f"{damage[-1]}; no checkpoint of {self.path.parent} loads: delete {names} to "
                                    f"compute the run again from generation 0 ({self.generations_lost()} generations "
                                    "it had computed)")
        return False

    def generations_lost(self) -> int:
        """The generations metrics.csv holds: what a run that cannot resume computes again."""
        from nsbench.results.run_folder import METRICS_FILE

        try:
            return max(sum(1 for _ in open(self.path.parent / METRICS_FILE, "rb")) - 1, 0)
        except OSError:
            return 0

    def discard(self) -> None:
        """The results are whole; the checkpoints have served."""
        self.path.unlink(missing_ok=True)
        self.path.with_name(PREVIOUS_FILE).unlink(missing_ok=True)
