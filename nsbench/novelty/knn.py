"""kNN novelty (Eq. 2 of the paper): mean distance to the k nearest behaviours in the archive."""

from __future__ import annotations

import numpy as np

from nsbench.novelty.archive import FIFOArchive

METRICS = ("euclidean", "sqeuclidean")


class KNNNovelty:
    """Exact, vectorised kNN over a FIFO archive of the `archive_size` most recent behaviours.

    metric="euclidean" (default) is what the authors' code computed; "sqeuclidean" is the
    paper's Eq. 2 as printed. With fewer than k behaviours archived, the mean runs over all
    of them; with none, novelty is 0 for everyone (so ranks tie and ES takes no novelty step).
    The archive is scanned in chunks, so memory stays bounded by chunk_rows x queries.
    """

    enabled = True

    def __init__(self, dim: int, k: int = 10, archive_size: int = 1000,
                 metric: str = "euclidean", chunk_rows: int = 65536):
        if metric not in METRICS:
            raise ValueError(f"metric={metric!r}: allowed are {', '.join(METRICS)}")
        if k < 1:
            raise ValueError(f"k={k}: must be >= 1")
        if archive_size < k:
            raise ValueError(f"archive_size={archive_size}: must be >= k={k}")
        self.k, self.metric, self.chunk_rows = int(k), metric, int(chunk_rows)
        self.archive = FIFOArchive(archive_size, dim)

    def score(self, behaviors: np.ndarray) -> np.ndarray:
        q = np.asarray(behaviors, dtype=np.float64)
        q = q.reshape(len(q), -1)
        data = self.archive.data
        if len(data) == 0:
            return np.zeros(len(q))
        k = min(self.k, len(data))
        q_sq = np.einsum("ij,ij->i", q, q)
        best = np.full((len(q), 0), np.inf)
        for start in range(0, len(data), self.chunk_rows):
            chunk = data[start : start + self.chunk_rows]
            d2 = q_sq[:, None] + np.einsum("ij,ij->i", chunk, chunk)[None, :] - 2.0 * (q @ chunk.T)
            np.maximum(d2, 0.0, out=d2)
            both = np.concatenate([best, d2], axis=1)
            kk = min(k, both.shape[1])
            best = np.partition(both, kk - 1, axis=1)[:, :kk]
        dist = best if self.metric == "sqeuclidean" else np.sqrt(best)
        return dist.mean(axis=1)

    def archive_data(self) -> np.ndarray:
        return self.archive.data

    def add(self, behaviors: np.ndarray) -> None:
        self.archive.add(behaviors)

    def update(self) -> None:
        """kNN has no model to fit (so no model loss)."""
        return None

    def state_dict(self) -> dict:
        return {"archive": self.archive.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        self.archive.load_state_dict(state["archive"])
