"""What crosses the doors between rooms: plain arrays in small records.

The evaluator hands the trainer `Rollouts` (one row per member); the trainer hands its
callbacks (writer, checkpoints, recorder, progress line) a `GenerationRecord`.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np


@dataclass
class Rollouts:
    returns: np.ndarray      # (m,) episode return
    behaviors: np.ndarray    # (m, L * d) flattened BC
    traces: np.ndarray       # (m, L, 2) display path, NaN if the task has none
    steps: np.ndarray        # (m,) control steps taken
    obs_sum: np.ndarray      # (m, obs_dim) per-member sum of observations seen (obs normalisation)
    obs_sumsq: np.ndarray    # (m, obs_dim)
    obs_count: np.ndarray    # (m,)
    qpos: np.ndarray | None = None  # (m, horizon + 1, nq) every step's joint positions, when asked for

    def take(self, idx) -> "Rollouts":
        return Rollouts(*(_rows(getattr(self, f.name), idx) for f in fields(self)))

    def split(self, n: int) -> tuple["Rollouts", "Rollouts"]:
        """(the first n rows: the population, the row after them: the centre)."""
        return self.take(slice(0, n)), self.take(slice(n, n + 1))

    @staticmethod
    def concat(parts: list["Rollouts"]) -> "Rollouts":
        return Rollouts(*(_joined([getattr(p, f.name) for p in parts]) for f in fields(Rollouts)))


def _rows(value, idx):
    return None if value is None else value[idx]


def _joined(values):
    return None if any(v is None for v in values) else np.concatenate(values)


@dataclass
class GenerationRecord:
    """Everything a logger may want about one generation, as plain arrays."""
    generation: int
    metrics: dict                 # one value per name in nsbench.core.metrics.METRICS (but wall_time)
    population: Rollouts
    centre: Rollouts
    novelty: np.ndarray           # the population's novelty values (zeros without a scorer)
    archive: np.ndarray | None    # the behaviours the scorer keeps (None without a scorer)


def mirrored_order(n: int) -> np.ndarray:
    """The authors' member order: all +eps members, then all -eps members (nsbench interleaves
    the pairs: member 2j is +eps_j, member 2j+1 is -eps_j)."""
    return np.r_[np.arange(0, n, 2), np.arange(1, n, 2)]
