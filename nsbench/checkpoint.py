"""Checkpoints: the trainer's full state, written atomically, loaded without unpickling code.

numpy arrays are stored as torch tensors so `torch.load(weights_only=True)` can read the file.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np
import torch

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
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        torch.save(_to_torch(state), tmp)
        with open(tmp, "rb") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def load(path: Path) -> dict:
    try:
        return torch.load(Path(path), weights_only=True)
    except Exception as exc:  # truncated zip, bad pickle opcode, forbidden global
        raise ValueError(f"{path}: corrupted checkpoint ({type(exc).__name__}: {exc})") from exc
