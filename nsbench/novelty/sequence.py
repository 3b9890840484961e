"""Sequence-autoencoder novelty: the paper's second conjecture (Sec. VI), that a sequence model,
free of the fixed-length assumption, encodes behaviours better than the MLP autoencoder.

A behaviour is read as its L points in time, each point the BC's d values at one sample. A GRU
encoder reads the points up to the episode's end; its state there is the code. A GRU decoder,
started from the code and fed it at every step, writes the points back. Novelty is the squared
error per point (summed over the d values, averaged over the points the episode had), so a
short episode and a full one compare. The points after an episode's end (the evaluator holds
the last position there, envs/behaviors.py sample_steps) are masked: the encoder's state is
taken at the last real point and the decoder's error counts only real points, and because both
GRUs only look back, the held points change nothing (tests/novelty/test_sequence.py).
lengths="fixed" reads all L points as today's MLP autoencoder does, the held ones included, so
the two models can be compared on the same input.

It trains online like AENovelty: `steps_per_generation` Adam minibatch steps per generation on a
FIFO behaviour buffer (buffer=online: on one generation). It has no batch_key, so a fleet runs
each one alone (novelty/together.py).
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from nsbench.novelty.adam import Adam
from nsbench.novelty.archive import FIFOArchive
from nsbench.novelty.base import TrainedScorerState

LENGTHS = ("episode", "fixed")


class SequenceAutoencoder(nn.Module):
    def __init__(self, point_dim: int, hidden: int):
        super().__init__()
        self.encoder = nn.GRU(point_dim, hidden, batch_first=True)
        self.decoder = nn.GRU(hidden, hidden, batch_first=True)
        self.readout = nn.Linear(hidden, point_dim)

    def forward(self, x: torch.Tensor, points: torch.Tensor) -> torch.Tensor:
        """x (b, L, d) and each row's real points (b,) -> the reconstruction (b, L, d). Rows past
        their real points are computed too and ignored by the caller's mask."""
        states, _ = self.encoder(x)                                   # (b, L, H), step t sees points <= t
        code = states[torch.arange(len(x)), points - 1]               # the state at the last real point
        steps = code.unsqueeze(1).expand(-1, x.shape[1], -1).contiguous()
        out, _ = self.decoder(steps, code.unsqueeze(0).contiguous())  # decoder step t: the code, t times
        return self.readout(out)


class SeqAENovelty(TrainedScorerState):
    """Novelty of a behaviour (L * d values, point by point) = its mean squared error per real
    point under a GRU sequence autoencoder trained on the behaviour buffer. `steps` (each row's
    episode length in control steps, Rollouts.steps) tells the real points; without it, all L are."""

    enabled = True

    def __init__(self, dim: int, samples, hidden: int = 64, archive_size: int = 1000,
                 batch_size: int = 100, lr: float = 1e-3, steps_per_generation: int = 5,
                 lengths: str = "episode", seed: int = 0):
        if lengths not in LENGTHS:
            raise ValueError(f"lengths={lengths!r}: allowed are {', '.join(LENGTHS)}")
        points = len(samples)
        if dim % points:
            raise ValueError(f"dim={dim}: must be a multiple of points={points} (L points of d values each)")
        if int(steps_per_generation) < 1:
            raise ValueError(f"steps_per_generation={steps_per_generation}: must be an integer >= 1")
        self.dim, self.points, self.point_dim = int(dim), int(points), int(dim) // int(points)
        self.samples = np.asarray(samples, dtype=np.int64)  # envs/behaviors.py sample_steps, from run/build.py
        self.lengths, self.batch_size, self.lr = lengths, int(batch_size), float(lr)
        self.steps_per_generation = int(steps_per_generation)
        self.generator = torch.Generator().manual_seed(int(seed))
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(int(seed))
            self.model = SequenceAutoencoder(self.point_dim, int(hidden)).double()
        self.optimizer = Adam(self.model.parameters(), lr=self.lr)
        self.archive = FIFOArchive(archive_size, self.dim + 1)  # each row: the behaviour, then its real points

    def real_points(self, n: int, steps: np.ndarray | None) -> np.ndarray:
        """Each row's points sampled while its episode ran: the samples before its last step,
        and the one that recorded where it ended (lengths=fixed, or no steps given: all L)."""
        if steps is None or self.lengths == "fixed":
            return np.full(n, self.points)
        ended = np.searchsorted(self.samples, np.asarray(steps, dtype=np.int64)) + 1  # the first sample at or after the end
        return np.minimum(ended, self.points)

    def _error(self, x: torch.Tensor, points: torch.Tensor) -> torch.Tensor:
        """(b, L*d) behaviours and (b,) real points -> (b,) squared error per real point."""
        seq = x.reshape(len(x), self.points, self.point_dim)
        err = ((self.model(seq, points) - seq) ** 2).sum(dim=-1)                     # (b, L)
        mask = torch.arange(self.points).unsqueeze(0) < points.unsqueeze(1)
        return (err * mask).sum(dim=1) / points

    @torch.no_grad()
    def score(self, behaviors: np.ndarray, steps: np.ndarray | None = None) -> np.ndarray:
        x = torch.as_tensor(np.ascontiguousarray(behaviors, dtype=np.float64).reshape(-1, self.dim))
        points = torch.as_tensor(self.real_points(len(x), steps))
        return self._error(x, points).numpy()

    def add(self, behaviors: np.ndarray, centre: bool = True, steps: np.ndarray | None = None) -> None:
        rows = np.asarray(behaviors).reshape(-1, self.dim)  # the archive stores float64
        self.archive.add(np.column_stack([rows, self.real_points(len(rows), steps)]))

    def update(self) -> float | None:
        """steps_per_generation Adam steps on random minibatches of the buffer; the mean loss
        of the last one (None while the buffer is empty)."""
        n = len(self.archive)
        if n == 0:
            return None
        data = torch.as_tensor(self.archive.data)
        for _ in range(self.steps_per_generation):  # at least one (__init__)
            batch = data[torch.randint(n, (min(self.batch_size, n),), generator=self.generator)]
            loss = self._error(batch[:, :-1], batch[:, -1].long()).mean()
            self.optimizer.zero_grad()
            loss.backward()
            self.optimizer.step()
        return float(loss.detach())

    def archive_data(self) -> np.ndarray:
        return self.archive.data[:, :-1]
