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

import math

import numpy as np
import torch
from torch import nn

from nsbench.core.records import mirrored_order
from nsbench.novelty.adam import Adam
from nsbench.novelty.archive import FIFOArchive, FirstArchive
from nsbench.novelty.base import MASKS, TrainedScorerState


def _stacked_state(params: list[torch.Tensor], optimizers: list[Adam]) -> dict:
    """R optimisers' Adam state (moments per element, one step count: batch_key keeps it one)
    as the state of one Adam over the stacked parameters."""
    per_model = [[opt.state.get(p) for p in opt.param_groups[0]["params"]] for opt in optimizers]
    state = {}
    for stacked, states in zip(params, zip(*per_model)):
        if states[0]:
            state[stacked] = {k: torch.stack([st[k] for st in states]) if v.dim() else v.clone()
                              for k, v in states[0].items()}
    return state


def _layer(x: torch.Tensor, weight: torch.Tensor, bias: torch.Tensor) -> torch.Tensor:
    """x (..., b, in) through weight (..., out, in) and bias (..., out): one model's layer, or
    the same layer of R stacked models (a leading R on all three). Either way each row's
    arithmetic is the same, so a model stacked with others computes what it computes alone."""
    return torch.matmul(x, weight.transpose(-1, -2)) + bias.unsqueeze(-2)


def _sigmoid(z: torch.Tensor) -> torch.Tensor:
    """sigmoid of each model's slice on its own (a leading R axis: R stacked models). torch
    evaluates exp in vector lanes and the leftover elements one by one, in the last bits differently,
    and where the split falls depends on the whole tensor's size: applied to R models at once, an
    element could be a lane in one case and a leftover in the other. Slice by slice, each model's
    tensor has the shape it has alone, so stacked and alone agree bit for bit (test_together)."""
    if z.dim() < 3:  # one model alone (a stack of one unbinds to the same tensor: bit for bit alike)
        return torch.sigmoid(z)
    return torch.stack([torch.sigmoid(one) for one in z.unbind(0)])


def sparse_code(h: torch.Tensor, active: int, mask: str, batch_union: bool = False) -> torch.Tensor:
    """Zero all but `active` code units of each row (the last axis): its largest (topk), or its
    smallest (mask="authors"; with batch_union, the union over the batch's rows, the second-to-last axis)."""
    if mask == "authors":
        smallest = torch.argsort(h)[..., :active]  # (argsort and topk work on the last axis)
        keep = torch.zeros_like(h).scatter_(-1, smallest, 1.0)
        if batch_union:
            keep = keep.amax(dim=-2, keepdim=True).expand_as(h)
        return h * keep
    if active < h.shape[-1]:
        top = torch.topk(h, active).indices
        h = h * torch.zeros_like(h).scatter_(-1, top, 1.0)
    return h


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

    def encode(self, x: torch.Tensor, batch_union: bool = False, params=None) -> torch.Tensor:
        """batch_union (mask="authors" in training): the union of every row's kept units.
        params: the encoder's (weight, bias) pairs stacked over models (forward_stacked)."""
        params = params or [(layer.weight, layer.bias) for layer in self.encoder]
        for weight, bias in params:
            x = _sigmoid(_layer(x, weight, bias))
        return sparse_code(x, self.active, self.mask, batch_union)

    def decode(self, h: torch.Tensor, params=None) -> torch.Tensor:
        params = params or [(layer.weight, layer.bias) for layer in self.decoder]
        for i, (weight, bias) in enumerate(params):
            h = _layer(h, weight, bias)
            if i < len(params) - 1:
                h = _sigmoid(h)
        return h

    def forward(self, x: torch.Tensor, batch_union: bool = False) -> torch.Tensor:
        return self.decode(self.encode(x, batch_union))

    def forward_stacked(self, x: torch.Tensor, params: list[torch.Tensor], batch_union: bool) -> torch.Tensor:
        """x (R, b, D) through R models of this one's shape, whose parameters are `params`:
        each of this model's parameters (in .parameters() order) stacked over the R models."""
        pairs = list(zip(params[0::2], params[1::2]))
        half = len(self.encoder)
        return self.decode(self.encode(x, batch_union, pairs[:half]), pairs[half:])


ARCHIVE_ORDERS = ("interleaved", "mirrored")
ARCHIVE_POLICIES, BATCH_ORDERS, LOSSES = ("fifo", "first"), ("random", "fixed"), ("sse", "mse")


class AENovelty(TrainedScorerState):
    """Novelty = the reconstruction error of b (summed over the BC; loss="mse": its mean).
    `update()` takes `steps_per_generation` Adam minibatch steps on the archive of behaviours
    (the paper's behaviour buffer), or, if `epochs_per_generation` is set, that many passes over
    it. `reset_optimizer` starts a fresh Adam every generation, `reset_per_pass` every pass."""

    enabled = True

    def __init__(self, dim: int, hidden=(100,), sparsity: float = 0.25, archive_size: int = 1000,
                 batch_size: int = 100, lr: float = 1e-3, steps_per_generation: int = 5,
                 epochs_per_generation: int | None = None, reset_optimizer: bool = False,
                 reset_per_pass: bool = False, batch_order: str = "random", loss: str = "sse",
                 mask: str = "topk", archive_policy: str = "fifo", archive_order: str = "interleaved",
                 seed: int = 0):
        hidden = tuple(int(h) for h in hidden)
        if not hidden or min(hidden) < 1:
            raise ValueError(f"hidden={list(hidden)}: needs at least one layer of >= 1 unit")
        if archive_order not in ARCHIVE_ORDERS:
            raise ValueError(f"archive_order={archive_order!r}: allowed are {', '.join(ARCHIVE_ORDERS)}")
        if archive_policy not in ARCHIVE_POLICIES:
            raise ValueError(f"archive_policy={archive_policy!r}: allowed are {', '.join(ARCHIVE_POLICIES)}")
        if batch_order not in BATCH_ORDERS:
            raise ValueError(f"batch_order={batch_order!r}: allowed are {', '.join(BATCH_ORDERS)}")
        if loss not in LOSSES:
            raise ValueError(f"loss={loss!r}: allowed are {', '.join(LOSSES)}")
        if int(steps_per_generation) < 1 or (epochs_per_generation is not None and int(epochs_per_generation) < 1):
            raise ValueError(f"steps_per_generation={steps_per_generation}, epochs_per_generation="
                             f"{epochs_per_generation}: each must be an integer >= 1 (epochs may be None)")
        if batch_order == "fixed" and not epochs_per_generation:
            raise ValueError("batch_order='fixed' needs epochs_per_generation (passes in stored order)")
        self.dim, self.batch_size, self.lr = int(dim), int(batch_size), float(lr)
        self.steps_per_generation = int(steps_per_generation)
        self.epochs_per_generation = epochs_per_generation
        self.reset_optimizer, self.reset_per_pass = reset_optimizer, reset_per_pass
        self.batch_order, self.loss, self.archive_order = batch_order, loss, archive_order
        self.generator = torch.Generator().manual_seed(int(seed))
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(int(seed))
            self.model = KSparseAutoencoder(self.dim, hidden, sparsity, mask).double()
        self.optimizer = Adam(self.model.parameters(), lr=self.lr)
        self.archive = (FIFOArchive if archive_policy == "fifo" else FirstArchive)(archive_size, self.dim)

    def _error(self, x: torch.Tensor, params: list[torch.Tensor], batch_union: bool) -> torch.Tensor:
        """Per-sample reconstruction error of x (R, b, D) by R stacked models: (R, b), summed
        over the BC (sse) or its mean (mse)."""
        err = ((self.model.forward_stacked(x, params, batch_union) - x) ** 2).sum(dim=-1)
        return err / self.dim if self.loss == "mse" else err

    def score(self, behaviors: np.ndarray, steps: np.ndarray | None = None) -> np.ndarray:
        return AENovelty.score_many([self], [behaviors])[0]

    def update(self) -> float | None:
        """Train on the archive; returns the mean per-sample loss of the last minibatch."""
        return AENovelty.update_many([self])[0]

    def archive_data(self) -> np.ndarray:
        return self.archive.data

    def add(self, behaviors: np.ndarray, centre: bool = True, steps: np.ndarray | None = None) -> None:
        """A generation's behaviours: its members (and, with centre=True, the centre last). With
        archive_order="mirrored" the members go in as the authors' code adds them (estimators.py
        _parse_obj_values at 612a1c7): every +eps member, then every -eps member, then the centre."""
        rows = np.asarray(behaviors)
        if self.archive_order == "mirrored":
            members = len(rows) - 1 if centre else len(rows)
            rows = rows[np.r_[mirrored_order(members), np.arange(members, len(rows))]]
        self.archive.add(rows)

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

    def batch_key(self, behaviors: np.ndarray | None = None):
        """Scorers with equal keys are scored together (score_many, given the behaviours) or
        trained together (update_many): one architecture and set of options, and for training
        archives of one length and optimisers at one step."""
        model = ("ae", self.dim,
                 tuple(p.shape for p in self.model.parameters()), self.model.active,
                 self.model.mask, self.loss)
        if behaviors is not None:
            return (*model, np.shape(behaviors))
        # (a reset optimiser holds the same steps in every run of a group: counting them changes nothing)
        steps = () if self.reset_optimizer else tuple({float(v["step"]) for v in self.optimizer.state.values()})
        return (*model, self.batch_size, self.lr, self.steps_per_generation, self.epochs_per_generation,
                self.batch_order, self.reset_optimizer, self.reset_per_pass, len(self.archive), steps)

    @staticmethod
    def _stacked_parameters(scorers: list["AENovelty"]) -> list[torch.Tensor]:
        """Each parameter of the R models stacked (R, ...), as leaves the batched Adam steps."""
        per_model = [list(s.model.parameters()) for s in scorers]
        return [torch.stack([p.detach() for p in ps]).requires_grad_() for ps in zip(*per_model)]

    @staticmethod
    @torch.no_grad()
    def score_many(scorers: list["AENovelty"], behaviors: list[np.ndarray]) -> list[np.ndarray]:
        """Each scorer's novelty of its behaviours, every row scored alone (no batch union, as
        the authors scored one at a time), all scorers in one batched forward pass."""
        first = scorers[0]
        x = torch.stack([torch.as_tensor(np.ascontiguousarray(b, dtype=np.float64).reshape(-1, first.dim))
                         for b in behaviors])
        return list(first._error(x, AENovelty._stacked_parameters(scorers), batch_union=False).numpy())

    @staticmethod
    def update_many(scorers: list["AENovelty"]) -> list[float | None]:
        """Train R autoencoders of one batch_key together: one batched forward, backward and Adam
        step per minibatch for all of them, each on its own archive with its own minibatches,
        optimiser state and loss (the sum of the R losses: no gradient crosses models). Each
        model's arithmetic is the one it has alone (tests/novelty/test_together.py, bit for bit)."""
        first, n = scorers[0], len(scorers[0].archive)
        if n == 0:
            return [None] * len(scorers)
        params = AENovelty._stacked_parameters(scorers)
        optimizer = Adam(params, lr=first.lr)
        if not first.reset_optimizer:
            optimizer.state.update(_stacked_state(params, [s.optimizer for s in scorers]))
        data = [torch.as_tensor(s.archive.ordered() if s.batch_order == "fixed" else s.archive.data) for s in scorers]
        for passes in zip(*(s._passes(n) for s in scorers)):  # every scorer's draws from its own generator
            if first.reset_per_pass:
                optimizer = Adam(params, lr=first.lr)
            for idx in zip(*passes):
                x = torch.stack([rows[i] for rows, i in zip(data, idx)])  # only the minibatches are copied
                loss = first._error(x, params, batch_union=first.model.mask == "authors").mean(dim=1)
                optimizer.zero_grad()
                loss.sum().backward()
                optimizer.step()
        for r, s in enumerate(scorers):  # each model's weights and Adam state back to its own
            s.optimizer.state.clear()  # (its own Adam only holds the state: update_many steps the stacked one)
            for p, stacked in zip(s.model.parameters(), params):
                with torch.no_grad():
                    p.copy_(stacked[r])
                if stacked in optimizer.state:
                    s.optimizer.state[p] = {k: (v[r] if v.dim() else v).clone() for k, v in optimizer.state[stacked].items()}
        return [float(v) for v in loss.detach()]
