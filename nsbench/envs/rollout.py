"""What an evaluator returns for one population: plain arrays, one row per member."""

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

    def take(self, idx) -> "Rollouts":
        return Rollouts(*(getattr(self, f.name)[idx] for f in fields(self)))

    @staticmethod
    def concat(parts: list["Rollouts"]) -> "Rollouts":
        return Rollouts(*(np.concatenate([getattr(p, f.name) for p in parts]) for f in fields(Rollouts)))
