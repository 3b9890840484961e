"""Running mean/std of observations (optional observation normalisation, Salimans et al. 2017),
and its null object for runs without it."""

from __future__ import annotations

import numpy as np


class ObsNormalizer:
    """Statistics are frozen during a generation and updated from everything it observed."""

    enabled = True  # the evaluator sums observations for it

    def __init__(self, dim: int, eps: float = 1e-2):
        self.sum, self.sumsq, self.count, self.eps = np.zeros(dim), np.zeros(dim), 0, eps

    def update(self, rollouts) -> None:
        """Per-member sums (m, dim), added in member order (reproducible for any worker split)."""
        self.sum += np.asarray(rollouts.obs_sum).reshape(-1, self.sum.size).sum(0)
        self.sumsq += np.asarray(rollouts.obs_sumsq).reshape(-1, self.sum.size).sum(0)
        self.count += int(np.sum(rollouts.obs_count))

    def stats(self) -> tuple[np.ndarray, np.ndarray] | None:
        if self.count == 0:
            return None
        mean = self.sum / self.count
        var = np.maximum(self.sumsq / self.count - mean**2, 0.0)
        return mean, np.sqrt(var) + self.eps

    def state_dict(self) -> dict:
        return {"sum": self.sum.copy(), "sumsq": self.sumsq.copy(), "count": self.count}

    def load_state_dict(self, s: dict) -> None:
        # np.array copies them (a checkpoint written before 2026-12-25 gives torch tensors: float64 arrays too)
        self.sum, self.sumsq, self.count = np.array(s["sum"]), np.array(s["sumsq"]), int(s["count"])


class NoNormalizer:
    """es.obs_norm=false: raw observations, nothing tracked."""

    enabled = False

    def update(self, rollouts) -> None:
        pass

    def stats(self) -> None:
        return None

    state_dict = stats  # nothing to save

    def load_state_dict(self, state) -> None:
        pass

