"""What an evaluator returns for one population: plain arrays, one row per member."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Rollouts:
    returns: np.ndarray      # (m,) episode return
    behaviors: np.ndarray    # (m, L * d) flattened BC
    traces: np.ndarray       # (m, L, 2) display path, NaN if the task has none
    steps: np.ndarray        # (m,) control steps taken
    obs_sum: np.ndarray      # (obs_dim,) sum of all observations seen (for obs normalisation)
    obs_sumsq: np.ndarray    # (obs_dim,)
    obs_count: int

    def take(self, idx) -> "Rollouts":
        return Rollouts(self.returns[idx], self.behaviors[idx], self.traces[idx], self.steps[idx],
                        self.obs_sum, self.obs_sumsq, self.obs_count)
