"""Checkpoints: the trainer's full state, written atomically, loaded without unpickling code.

numpy arrays are stored as torch tensors so `torch.load(weights_only=True)` can read the file.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from nsbench.atomic import atomic_write

CHECKPOINT_FILE = "checkpoint.pt"


def _to_torch(x):
    if isinstance(x, np.ndarray):
        return torch.from_numpy(np.ascontiguousarray(x))
    if isinstance(x, dict):
        return {k: _to_torch(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return type(x)(_to_torch(v) for v in x)
    return x


def save(path: Path, state: dict) -> None:
    atomic_write(path, lambda tmp: torch.save(_to_torch(state), tmp))


def load(path: Path) -> dict:
    try:
        return torch.load(Path(path), weights_only=True)
    except Exception as exc:  # truncated zip, bad pickle opcode, forbidden global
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
        """Load the trainer's state from this run's checkpoint if there is one of this config."""
        if not self.path.exists():
            return False
        state = load(self.path)
        if state.get("config_hash") != self.config_hash:
            return False
        self.trainer.load_state_dict(state)
        return True

    def discard(self) -> None:
        """The results are whole; the checkpoint has served."""
        self.path.unlink(missing_ok=True)


def kept_hash(run_dir: Path) -> str | None:
    """The config hash of the run a folder keeps: a complete one, or one its checkpoint resumes
    (interrupted, killed while running, failed after a checkpoint); else None."""
    from nsbench.results import read_run_json

    try:
        info = read_run_json(run_dir)
    except ValueError:
        return None
    if not info or not (info.get("status") == "complete" or (Path(run_dir) / CHECKPOINT_FILE).exists()):
        return None
    return info.get("config_hash")
