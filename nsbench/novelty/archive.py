"""A FIFO ring buffer of behaviours: the archive of both scorers (the paper calls the AE's its behaviour buffer)."""

from __future__ import annotations

import numpy as np


class FIFOArchive:
    """Keeps the `capacity` most recent rows; `.data` is a view in ring order (the slot each row was
    written to), which a checkpoint keeps: the AE's minibatches are drawn by index into it."""

    def __init__(self, capacity: int, dim: int):
        if capacity < 1:
            raise ValueError(f"archive capacity={capacity}: must be >= 1")
        self.capacity, self.dim = int(capacity), int(dim)
        self._buf = np.zeros((self.capacity, self.dim))  # float64: rows are converted as they are stored
        self._head = 0  # next slot to write
        self._count = 0

    def __len__(self) -> int:
        return self._count

    @property
    def data(self) -> np.ndarray:
        return self._buf[: self._count]

    def add(self, rows: np.ndarray) -> None:
        rows = np.asarray(rows).reshape(-1, self.dim)
        if len(rows) >= self.capacity:
            rows = rows[-self.capacity :]
        idx = (self._head + np.arange(len(rows))) % self.capacity
        self._buf[idx] = rows
        self._head = int((self._head + len(rows)) % self.capacity)
        self._count = min(self.capacity, self._count + len(rows))

    def ordered(self) -> np.ndarray:
        """Rows oldest first (for tests and checkpoints)."""
        if self._count < self.capacity:
            return self._buf[: self._count].copy()
        return np.roll(self._buf, -self._head, axis=0)

    def state_dict(self) -> dict:
        return {"rows": self.ordered(), "head": self._head}

    def load_state_dict(self, state: dict) -> None:
        """The rows back in the slots they lay in. A checkpoint without "head" (written before
        2026-12-25) restores them oldest first, as it always did: that run resumes as it would have."""
        self._head, self._count = 0, 0
        self.add(state["rows"])
        head = int(state.get("head", 0))
        if self._count == self.capacity and head:
            self._buf, self._head = np.roll(self._buf, head, axis=0), head


class FirstArchive(FIFOArchive):
    """Keeps the first `capacity` rows ever added and ignores the rest: the authors' AE buffer
    (behaviors[:archive_size] in rajcscw/novelty-guided-rl at 612a1c7, novelty_components/
    AENovelty.py _add_behaviors), frozen once full. A defect, kept as an option."""

    def add(self, rows: np.ndarray) -> None:
        rows = np.asarray(rows).reshape(-1, self.dim)[: self.capacity - self._count]
        self._buf[self._count : self._count + len(rows)] = rows
        self._count += len(rows)
