"""behaviors.npz: where every evaluated member's episode ended, generation by generation (the
last point of its BC, with its return), for pictures such as the maze figure's final positions.

Written with the checkpoints and at the end, so a resumed run keeps the generations it had
(rows past the resumed generation are dropped, then written again as the run recomputes them).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from nsbench.core.atomic import atomic_write
from nsbench.results.run_folder import BEHAVIORS_FILE, read_behavior_arrays


class BehaviorLog:
    """Callback: keeps each generation's final BC points and returns; `save()` writes them."""

    def __init__(self, run_dir: Path, bc_dim: int, every: int, start: int = 0):
        self.path, self.bc_dim, self.every = Path(run_dir) / BEHAVIORS_FILE, bc_dim, every
        self.generation, self.final, self.returns = [], [], []
        if start and self.path.exists():
            old = read_behavior_arrays(run_dir)
            keep = old["generation"] < start
            self.generation = list(old["generation"][keep])
            self.final, self.returns = list(old["final"][keep]), list(old["returns"][keep])

    def on_generation(self, record) -> None:
        rows = np.concatenate([record.population.behaviors, record.centre.behaviors])
        self.generation.append(record.generation)
        self.final.append(rows.reshape(len(rows), -1, self.bc_dim)[:, -1].astype(np.float32))
        self.returns.append(np.concatenate([record.population.returns, record.centre.returns]).astype(np.float32))
        if self.every and (record.generation + 1) % self.every == 0:
            self.save()

    def save(self) -> None:
        if not self.generation:
            return
        arrays = {"generation": np.asarray(self.generation), "final": np.stack(self.final),
                  "returns": np.stack(self.returns)}

        def write(tmp):
            with open(tmp, "wb") as f:  # a file object: np.savez would add .npz to a path
                np.savez(f, **arrays)

        atomic_write(self.path, write)
