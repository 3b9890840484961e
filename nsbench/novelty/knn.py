"""kNN novelty (Eq. 2 of the paper): mean distance to the k nearest behaviours in the archive."""

from __future__ import annotations

import numpy as np

from nsbench.core.records import mirrored_order
from nsbench.novelty.archive import FIFOArchive

METRICS = ("euclidean", "sqeuclidean")
CHUNK_ROWS = 65536  # archive rows per distance block: any size gives the same distances (tested at 7)


class KNNNovelty:
    """Exact, vectorised kNN over a FIFO archive of the `archive_size` most recent behaviours.

    metric="euclidean" (default) is what the authors' code computed; "sqeuclidean" is the
    paper's Eq. 2 as printed. With fewer than k behaviours archived, the mean runs over all
    of them; with none, novelty is 0 for everyone (so ranks tie and ES takes no novelty step).
    The archive is scanned in chunks, so memory stays bounded by chunk_rows x queries.

    The authors' rules (rajcscw/novelty-guided-rl at 612a1c7, novelty_components/KNNNovelty.py
    and core_components/estimators.py _parse_obj_values), each an option: sequential=True
    scores the members one at a time in their order (+eps members first), each added to the
    archive before the next is scored; zero_until_k=True gives novelty 0 until more than k
    behaviours were ever archived.
    """

    enabled = True

    def __init__(self, dim: int, k: int = 10, archive_size: int = 1000, metric: str = "euclidean",
                 sequential: bool = False, zero_until_k: bool = False, chunk_rows: int = CHUNK_ROWS):
        if metric not in METRICS:
            raise ValueError(f"metric={metric!r}: allowed are {', '.join(METRICS)}")
        if k < 1:
            raise ValueError(f"k={k}: must be >= 1")
        if archive_size < k:
            raise ValueError(f"archive_size={archive_size}: must be >= k={k}")
        self.k, self.metric, self.chunk_rows = int(k), metric, int(chunk_rows)
        self.sequential, self.zero_until_k = sequential, zero_until_k
        self.archive = FIFOArchive(archive_size, dim)
        self.seen = 0  # behaviours ever archived

    def score(self, behaviors: np.ndarray, steps: np.ndarray | None = None) -> np.ndarray:
        q = np.asarray(behaviors, dtype=np.float64)
        q = q.reshape(len(q), -1)
        if self.sequential:
            return self._score_sequentially(q)
        if self.zero_until_k and self.seen <= self.k:
            return np.zeros(len(q))
        return self._mean_distance(q, self.archive.data)

    def _score_sequentially(self, q: np.ndarray) -> np.ndarray:
        """Each member against the archive as it stands, then appended to it (a FIFO window)."""
        window, seen, out = self.archive.ordered(), self.seen, np.zeros(len(q))
        for i in mirrored_order(len(q)):
            if not (self.zero_until_k and seen <= self.k):
                out[i] = self._mean_distance(q[None, i], window)[0]
            window = np.vstack([window, q[None, i]])[-self.archive.capacity :]
            seen += 1
        return out

    def _mean_distance(self, q: np.ndarray, data: np.ndarray) -> np.ndarray:
        if len(data) == 0:
            return np.zeros(len(q))
        k = min(self.k, len(data))
        q_sq = np.einsum("ij,ij->i", q, q)
        best = None  # the k smallest squared distances so far, per query
        for start in range(0, len(data), self.chunk_rows):
            chunk = data[start : start + self.chunk_rows]
            c_sq = np.einsum("ij,ij->i", chunk, chunk)
            d2 = q_sq[:, None] + c_sq[None, :] - 2.0 * (q @ chunk.T)
            np.maximum(d2, 0.0, out=d2)  # rounding can leave a point's distance to itself below 0
            both = d2 if best is None else np.concatenate([best, d2], axis=1)
            kk = min(k, both.shape[1])
            best = np.partition(both, kk - 1)[:, :kk]  # each row's kk smallest (partition works on the last axis)
        # partition leaves the k nearest in an order that depends on numpy's SIMD loops (AVX2 and
        # AVX-512 sort differently): sorted, their mean sums in one order on every CPU
        best = np.sort(best, axis=1)
        dist = best if self.metric == "sqeuclidean" else np.sqrt(best)
        return dist.mean(axis=1)

    def archive_data(self) -> np.ndarray:
        return self.archive.data

    def add(self, behaviors: np.ndarray, centre: bool = True, steps: np.ndarray | None = None) -> None:
        """The population's behaviours, then (centre=True) the centre's, the last row."""
        rows = np.asarray(behaviors).reshape(len(behaviors), -1)  # the archive stores float64
        if self.sequential:  # in the order they were scored, then the centre
            # (for an even count of members the last row sorts last either way: mirrored_order(2k - 1) + [2k - 1]
            # is mirrored_order(2k))
            members = len(rows) - 1 if centre else len(rows)
            rows = rows[np.r_[mirrored_order(members), np.arange(members, len(rows))]]
        self.archive.add(rows)
        self.seen += len(rows)

    def update(self) -> None:
        """kNN has no model to fit (so no model loss)."""
        return None

    def state_dict(self) -> dict:
        return {"archive": self.archive.state_dict(), "seen": self.seen}

    def load_state_dict(self, state: dict) -> None:
        self.archive.load_state_dict(state["archive"])
        self.seen = int(state.get("seen", len(self.archive)))
