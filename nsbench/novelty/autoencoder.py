"""Autoencoder novelty (Sec. IV): reconstruction error of a k-sparse autoencoder trained online.

Encoder layers are sigmoid, the decoder mirrors them with an identity output. In the forward
pass only the top ceil(sparsity * Z) code units of each sample are kept (Makhzani & Frey's
k-sparse autoencoder); the rest are zeroed, so gradients flow only through the kept units.
"""

from __future__ import annotations

import copy
import math

import numpy as np
import torch
from torch import nn

from nsbench.novelty.archive import FIFOArchive


class KSparseAutoencoder(nn.Module):
    def __init__(self, dim: int, hidden: tuple[int, ...], sparsity: float):
        super().__init__()
        if not 0.0 < sparsity <= 1.0:
            raise ValueError(f"sparsity={sparsity}: must be in (0, 1]")
        sizes = [dim, *hidden]
        self.encoder = nn.ModuleList(nn.Linear(sizes[i], sizes[i + 1]) for i in range(len(hidden)))
        back = sizes[::-1]
        self.decoder = nn.ModuleList(nn.Linear(back[i], back[i + 1]) for i in range(len(hidden)))
        self.code_size = hidden[-1]
        self.active = math.ceil(sparsity * self.code_size)

    def encode(self, x: torch.Tensor) -> torch.Tensor:
        for layer in self.encoder:
            x = torch.sigmoid(layer(x))
        if self.active < self.code_size:
            top = torch.topk(x, self.active, dim=1).indices
            mask = torch.zeros_like(x).scatter_(1, top, 1.0)
            x = x * mask
        return x

    def decode(self, h: torch.Tensor) -> torch.Tensor:
        for i, layer in enumerate(self.decoder):
            h = layer(h)
            if i < len(self.decoder) - 1:
                h = torch.sigmoid(h)
        return h

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.decode(self.encode(x))


class AENovelty:
    """Novelty = sum of squared reconstruction errors of b. `update()` takes
    `steps_per_generation` Adam minibatch steps on the FIFO archive of behaviours (the paper's
    behaviour buffer), or, if
    `epochs_per_generation` is set, that many passes over the archive (the authors' variant).
    `reset_optimizer=True` starts a fresh Adam every generation, as the authors' code did."""

    enabled = True

    def __init__(self, dim: int, hidden=(100,), sparsity: float = 0.25, archive_size: int = 1000,
                 batch_size: int = 100, lr: float = 1e-3, steps_per_generation: int = 5,
                 epochs_per_generation: int | None = None, reset_optimizer: bool = False,
                 seed: int = 0):
        hidden = tuple(int(h) for h in hidden)
        if not hidden or min(hidden) < 1:
            raise ValueError(f"hidden={list(hidden)}: needs at least one layer of >= 1 unit")
        self.dim, self.batch_size, self.lr = int(dim), int(batch_size), float(lr)
        self.steps_per_generation = int(steps_per_generation)
        self.epochs_per_generation = epochs_per_generation
        self.reset_optimizer = reset_optimizer
        self.generator = torch.Generator().manual_seed(int(seed))
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(int(seed))
            self.model = KSparseAutoencoder(self.dim, hidden, sparsity).double()
        self.optimizer = torch.optim.Adam(self.model.parameters(), lr=self.lr)
        self.archive = FIFOArchive(archive_size, self.dim)

    @torch.no_grad()
    def score(self, behaviors: np.ndarray) -> np.ndarray:
        x = torch.as_tensor(np.ascontiguousarray(behaviors, dtype=np.float64).reshape(-1, self.dim))
        return ((self.model(x) - x) ** 2).sum(dim=1).numpy()

    def archive_data(self) -> np.ndarray:
        return self.archive.data

    def add(self, behaviors: np.ndarray) -> None:
        self.archive.add(behaviors)

    def _batches(self):
        n = len(self.archive)
        if self.epochs_per_generation:
            for _ in range(int(self.epochs_per_generation)):
                perm = torch.randperm(n, generator=self.generator)
                yield from perm.split(self.batch_size)
        else:
            for _ in range(self.steps_per_generation):
                yield torch.randint(n, (min(self.batch_size, n),), generator=self.generator)

    def update(self) -> float | None:
        """Train on the archive; returns the mean per-sample loss of the last minibatch."""
        if len(self.archive) == 0:
            return None
        if self.reset_optimizer:
            self.optimizer = torch.optim.Adam(self.model.parameters(), lr=self.lr)
        data = torch.as_tensor(self.archive.data)
        loss = torch.tensor(float("nan"))
        for idx in self._batches():
            x = data[idx]
            loss = ((self.model(x) - x) ** 2).sum(dim=1).mean()
            self.optimizer.zero_grad(set_to_none=True)
            loss.backward()
            self.optimizer.step()
        return float(loss.detach())

    def state_dict(self) -> dict:
        """A deep copy: later training never changes a state already taken."""
        return copy.deepcopy({"model": self.model.state_dict(), "optimizer": self.optimizer.state_dict(),
                "generator": self.generator.get_state(), "archive": self.archive.state_dict()})

    def load_state_dict(self, state: dict) -> None:
        self.model.load_state_dict(state["model"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.generator.set_state(state["generator"])
        self.archive.load_state_dict(state["archive"] if "archive" in state else state["buffer"])  # older name
