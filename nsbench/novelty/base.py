"""What the trainer asks of a novelty scorer, and the scorer of methods without novelty (ES)."""

from __future__ import annotations

from typing import Protocol

import numpy as np

# the k-sparse AE's masks (nsbench/novelty/autoencoder.py); here, so the config's schema can list
# them without importing torch
MASKS = ("topk", "authors")


class NoveltyScorer(Protocol):
    """Plain arrays in and out. The scorer keeps its own archive of behaviours. steps: each
    row's episode length in control steps (Rollouts.steps), for scorers that mask the BC's
    points after an episode's end (the sequence AE); the others read all L points and ignore it."""

    enabled: bool  # False only for NoNovelty: the run logs no novelty values

    def score(self, behaviors: np.ndarray, steps: np.ndarray | None = None) -> np.ndarray:
        """(m, D) behaviours -> (m,) novelty, against what is stored (not the batch itself)."""

    def add(self, behaviors: np.ndarray, centre: bool = True, steps: np.ndarray | None = None) -> None:
        """Store a generation's behaviours: its members, then (centre=True) the centre's, the last row."""

    def update(self) -> float | None:
        """Fit the scorer's model to what is stored; its loss, or None without a model."""

    def archive_data(self) -> np.ndarray | None:
        """The stored behaviours (rows, any order), for loggers."""

    def state_dict(self): ...

    def load_state_dict(self, state) -> None: ...


class NoNovelty:
    """ES: every member's novelty is 0 (all ranks tie, so novelty moves nothing), nothing stored."""

    enabled = False

    def score(self, behaviors: np.ndarray, steps: np.ndarray | None = None) -> np.ndarray:
        return np.zeros(len(behaviors))

    def add(self, behaviors: np.ndarray, centre: bool = True, steps: np.ndarray | None = None) -> None:
        pass

    def update(self) -> None:
        return None

    def archive_data(self) -> None:
        return None

    def state_dict(self) -> None:
        return None

    def load_state_dict(self, state) -> None:
        pass


class TrainedScorerState:
    """state_dict / load_state_dict of a scorer with a torch model, its Adam, its minibatch
    generator and its archive (AENovelty, SeqAENovelty): a deep copy, so later training never
    changes a state already taken. "buffer": the archive's older name in checkpoints."""

    def state_dict(self) -> dict:
        import copy

        return copy.deepcopy({"model": self.model.state_dict(), "optimizer": self.optimizer.state_dict(),
                              "generator": self.generator.get_state(), "archive": self.archive.state_dict()})

    def load_state_dict(self, state: dict) -> None:
        self.model.load_state_dict(state["model"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.generator.set_state(state["generator"])
        self.archive.load_state_dict(state["archive"] if "archive" in state else state["buffer"])

