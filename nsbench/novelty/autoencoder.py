"""Autoencoder novelty (Sec. IV): reconstruction error of a k-sparse autoencoder trained online.

Encoder layers are sigmoid, the decoder mirrors them with an identity output. In the forward
pass only the top ceil(sparsity * Z) code units of each sample are kept (Makhzani & Frey's
k-sparse autoencoder); the rest are zeroed, so gradients flow only through the kept units.

The authors' code (rajcscw/novelty-guided-rl at 612a1c7, novelty_components/AENovelty.py) did
several things differently; each is an option here, never the default: mask="authors" (a
defect: the floor(sparsity Z) *smallest* units, and on a batch the union of every row's),
archive_policy="first" (a defect: the first archive_size behaviours, frozen once full),
loss="mse", batch_order="fixed" passes, reset_per_pass (a fresh Adam for every pass).
"""

from __future__ import annotations

import copy
import math

import numpy as np
import torch
from torch import nn

from nsbench.novelty.archive import FIFOArchive, FirstArchive


MASKS = ("topk", "authors")


class KSparseAutoencoder(nn.Module):
    def __init__(self, dim: int, hidden: tuple[int, ...], sparsity: float, mask: str = "topk"):
        super().__init__()
        if not 0.0 < sparsity <= 1.0:
            raise ValueError(f"sparsity={sparsity}: must be in (0, 1]")
        if mask not in MASKS:
            raise ValueError(f"mask={mask!r}: allowed are {', '.join(MASKS)}")
        sizes = [dim, *hidden]
        self.encoder = nn.ModuleList(nn.Linear(sizes[i], sizes[i + 1]) for i in range(len(hidden)))
        back = sizes[::-1]
        self.decoder = nn.ModuleList(nn.Linear(back[i], back[i + 1]) for i in range(len(hidden)))
        self.code_size, self.mask = hidden[-1], mask
        self.active = math.ceil(sparsity * self.code_size) if mask == "topk" else int(self.code_size * sparsity)

    def encode(self, x: torch.Tensor, batch_union: bool = False) -> torch.Tensor:
        """batch_union (mask="authors" in training): the union of every row's kept units."""
        for layer in self.encoder:
            x = torch.sigmoid(layer(x))
        if self.mask == "authors":
            smallest = torch.argsort(x, dim=1)[:, : self.active]
            mask = torch.zeros_like(x)
            if batch_union:
                mask[:, smallest] = 1.0
            else:
                mask.scatter_(1, smallest, 1.0)
            return x * mask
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

    def forward(self, x: torch.Tensor, batch_union: bool = False) -> torch.Tensor:
        return self.decode(self.encode(x, batch_union))


class AENovelty:
    """Novelty = the reconstruction error of b (summed over the BC; loss="mse": its mean).
    `update()` takes `steps_per_generation` Adam minibatch steps on the archive of behaviours
    (the paper's behaviour buffer), or, if `epochs_per_generation` is set, that many passes over
    it. `reset_optimizer` starts a fresh Adam every generation, `reset_per_pass` every pass."""

    enabled = True

    def __init__(self, dim: int, hidden=(100,), sparsity: float = 0.25, archive_size: int = 1000,
                 batch_size: int = 100, lr: float = 1e-3, steps_per_generation: int = 5,
                 epochs_per_generation: int | None = None, reset_optimizer: bool = False,
                 reset_per_pass: bool = False, batch_order: str = "random", loss: str = "sse",
                 mask: str = "topk", archive_policy: str = "fifo", seed: int = 0):
        hidden = tuple(int(h) for h in hidden)
        if not hidden or min(hidden) < 1:
            raise ValueError(f"hidden={list(hidden)}: needs at least one layer of >= 1 unit")
        if batch_order == "fixed" and not epochs_per_generation:
            raise ValueError("batch_order='fixed' needs epochs_per_generation (passes in stored order)")
        self.dim, self.batch_size, self.lr = int(dim), int(batch_size), float(lr)
        self.steps_per_generation = int(steps_per_generation)
        self.epochs_per_generation = epochs_per_generation
        self.reset_optimizer, self.reset_per_pass = reset_optimizer, reset_per_pass
        self.batch_order, self.loss = batch_order, loss
        self.generator = torch.Generator().manual_seed(int(seed))
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(int(seed))
            self.model = KSparseAutoencoder(self.dim, hidden, sparsity, mask).double()
        self.optimizer = torch.optim.Adam(self.model.parameters(), lr=self.lr)
        self.archive = (FIFOArchive if archive_policy == "fifo" else FirstArchive)(archive_size, self.dim)

    def _error(self, x: torch.Tensor, batch_union: bool) -> torch.Tensor:
        """Per-sample reconstruction error: summed over the BC (sse) or its mean (mse)."""
        err = ((self.model(x, batch_union) - x) ** 2).sum(dim=1)
        return err / self.dim if self.loss == "mse" else err

    @torch.no_grad()
    def score(self, behaviors: np.ndarray) -> np.ndarray:
        x = torch.as_tensor(np.ascontiguousarray(behaviors, dtype=np.float64).reshape(-1, self.dim))
        return self._error(x, batch_union=False).numpy()  # one at a time, as the authors scored

    def archive_data(self) -> np.ndarray:
        return self.archive.data

    def add(self, behaviors: np.ndarray) -> None:
        self.archive.add(behaviors)

    def _passes(self, n: int):
        """Each pass's minibatch indices: epochs over the archive (shuffled, or in stored
        order), or one 'pass' of steps_per_generation random minibatches."""
        if self.epochs_per_generation:
            for _ in range(int(self.epochs_per_generation)):
                order = torch.arange(n) if self.batch_order == "fixed" else torch.randperm(n, generator=self.generator)
                yield order.split(self.batch_size)
        else:
            yield (torch.randint(n, (min(self.batch_size, n),), generator=self.generator)
                   for _ in range(self.steps_per_generation))

    def update(self) -> float | None:
        """Train on the archive; returns the mean per-sample loss of the last minibatch."""
        if len(self.archive) == 0:
            return None
        if self.reset_optimizer:
            self.optimizer = torch.optim.Adam(self.model.parameters(), lr=self.lr)
        data = torch.as_tensor(self.archive.ordered() if self.batch_order == "fixed" else self.archive.data)
        loss = torch.tensor(float("nan"))
        for batches in self._passes(len(data)):
            if self.reset_per_pass:
                self.optimizer = torch.optim.Adam(self.model.parameters(), lr=self.lr)
            for idx in batches:
                loss = self._error(data[idx], batch_union=self.model.mask == "authors").mean()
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
