"""Checkpoints: the trainer's full state, written atomically, verified and loaded without unpickling code.

A checkpoint is a zip archive of a JSON manifest (the state's tree: dicts with their key types, lists,
tuples, numbers, strings) and one `.npy` entry per array, numpy's own format read with
allow_pickle=False. So an ES or kNN run writes and reads its checkpoints without importing torch (its
start-up: docs/manual/performance.md); the AE's tensors are stored as arrays and come back as tensors,
bit for bit. Every entry carries a CRC-32 and every load checks them first (flipped bytes are an error,
not a resumed run on other numbers); the checkpoint before the last is kept (checkpoint.prev.pt) to
fall back on when the last one is damaged. Checkpoints written before 2026-12-25 are torch's own
format (torch.save) and still load, with torch.load(weights_only=True).
"""

from __future__ import annotations

import json
import logging
import math
import sys
import zipfile
from pathlib import Path

import numpy as np

from nsbench.core.atomic import atomic_write
from nsbench.results.run_folder import CHECKPOINT_FILE, PREVIOUS_FILE

log = logging.getLogger("nsbench")

MANIFEST = "manifest.json"
FORMAT = "nsbench-checkpoint/1"


class DamagedCheckpoint(ValueError):
    """No checkpoint of the run loads; the message says what to delete and what that recomputes."""


def _is_tensor(x) -> bool:
    torch = sys.modules.get("torch")  # a state holds tensors only where torch is loaded already
    return torch is not None and isinstance(x, torch.Tensor)


def _encode(x, arrays: list):
    """The manifest's node for x; its arrays appended to `arrays`. numpy scalars are 0-d arrays (np.float64
    is a float too: its type would be lost), tensors arrays of their own kind, floats that JSON cannot hold text."""
    if isinstance(x, (np.ndarray, np.generic)) or _is_tensor(x):
        kind = "tensor" if _is_tensor(x) else "scalar" if isinstance(x, np.generic) else "array"
        arrays.append(x.detach().cpu().numpy() if kind == "tensor" else np.asarray(x))
        return {kind: len(arrays) - 1}
    if x is None or isinstance(x, (bool, int, str)):
        return x
    if isinstance(x, float):
        return x if math.isfinite(x) else {"float": repr(x)}  # JSON has no NaN or infinity
    if isinstance(x, dict):
        if not all(isinstance(k, (str, int)) and not isinstance(k, bool) for k in x):
            raise TypeError(f"a checkpoint's dict keys are str or int, not {sorted({type(k).__name__ for k in x})}")
        return {"dict": [[k, _encode(v, arrays)] for k, v in x.items()]}
    if isinstance(x, (list, tuple)):
        return {type(x).__name__: [_encode(v, arrays) for v in x]}
    raise TypeError(f"a checkpoint holds arrays, numbers, strings, None, dicts, lists and tuples, "
                    f"not {type(x).__name__}")


def _decode(node, arrays: dict):
    if not isinstance(node, dict):
        return node
    (kind, value), = node.items()
    if kind == "float":
        return float(value)
    if kind == "array":
        return arrays[value]
    if kind == "scalar":
        return arrays[value][()]
    if kind == "tensor":
        import torch  # only a checkpoint that holds tensors (an AE's) loads torch

        return torch.from_numpy(arrays[value])
    if kind == "dict":
        return {k: _decode(v, arrays) for k, v in value}
    if kind in ("list", "tuple"):
        items = [_decode(v, arrays) for v in value]
        return items if kind == "list" else tuple(items)
    raise ValueError(f"unknown node {kind!r}")


def _write(f, state: dict) -> None:
    arrays: list = []
    manifest = {"format": FORMAT, "state": _encode(state, arrays)}
    with zipfile.ZipFile(f, "w", zipfile.ZIP_STORED) as archive:
        for i, a in enumerate(arrays):
            with archive.open(f"arrays/{i}.npy", "w", force_zip64=True) as entry:
                np.lib.format.write_array(entry, a, allow_pickle=False)
        archive.writestr(MANIFEST, json.dumps(manifest))


def save(path: Path, state: dict) -> None:
    """The new checkpoint replaces the last, which is kept as checkpoint.prev.pt."""
    path = Path(path)
    atomic_write(path, lambda tmp: _write(tmp, state), keep_previous=path.with_name(PREVIOUS_FILE))


def _read(archive: zipfile.ZipFile) -> dict:
    manifest = json.loads(archive.read(MANIFEST))
    if manifest.get("format") != FORMAT:
        raise ValueError(f"format {manifest.get('format')!r}, not {FORMAT!r}")
    arrays = {}
    for name in archive.namelist():
        if name.startswith("arrays/") and name.endswith(".npy"):
            with archive.open(name) as entry:
                arrays[int(name[len("arrays/"):-len(".npy")])] = np.lib.format.read_array(entry, allow_pickle=False)
    return _decode(manifest["state"], arrays)


def load(path: Path) -> dict:
    path = Path(path)
    try:
        with zipfile.ZipFile(path) as archive:
            bad = archive.testzip()
            legacy = MANIFEST not in archive.namelist()
            state = None if bad is not None or legacy else _read(archive)
    except Exception as exc:  # noqa: BLE001 -- a damaged file raises many kinds: cut short (EOFError), not a
        # zip (BadZipFile), a flipped flag in its directory (RuntimeError "encrypted", NotImplementedError), a
        # manifest of another shape (KeyError, TypeError, AttributeError): each one line, and the run falls back
        raise ValueError(f"{path}: corrupted checkpoint ({type(exc).__name__}: {exc})") from exc
    if bad is not None:
        raise ValueError(f"{path}: corrupted checkpoint (the CRC-32 of its entry {bad} does not match its bytes)")
    return _load_torch(path) if legacy else state


def _load_torch(path: Path) -> dict:
    """A checkpoint written with torch.save (before 2026-12-25): weights only, never unpickled code."""
    import torch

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
