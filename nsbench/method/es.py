"""Evolution Strategies over a flat parameter vector: ask for perturbations, tell scores.

The searcher knows nothing of environments or novelty: it is handed one score per
perturbation (already combined from reward and novelty ranks, nsbench.method.shaping) and takes one
step through its injected optimiser (nsbench.method.optim).
"""

from __future__ import annotations

import numpy as np

from nsbench.core import seeding
from nsbench.method.optim import SGD

UPDATES = ("full", "one_layer", "authors")


class ES:
    """grad = 1/(n sigma) * sum_i s_i eps_i (minus weight decay); theta += optimizer.step(grad).
    With SGD(lr) that is the paper's theta_{k+1} = theta_k + lr/(n sigma) sum_i s_i eps_i.
    Mirrored pairs +eps/-eps by default.

    update: "full" perturbs and steps all of theta (the paper); "one_layer" perturbs one random
    layer per generation and steps only it; "authors" perturbs one random layer and then steps
    every layer drawn so far with its last gradient estimate (rajcscw/novelty-guided-rl at
    612a1c7, core_components/models.py step_layer: the chosen layer's gradient is written into
    its .grad and torch.optim.SGD over all parameters steps; nothing zeroes .grad, a defect)."""

    def __init__(
        self,
        theta: np.ndarray,
        *,
        seed: int,
        sigma: float = 0.1,
        population: int = 50,
        mirrored: bool = True,
        optimizer=None,
        weight_decay: float = 0.0,
        layer_slices: list[slice] | None = None,
        update: str = "full",
    ):
        if mirrored and population % 2:
            raise ValueError(f"population={population}: mirrored sampling needs an even population")
        if update not in UPDATES:
            raise ValueError(f"update={update!r}: allowed are {', '.join(UPDATES)}")
        if update != "full" and not layer_slices:
            raise ValueError(f"update={update!r} needs the policy's layer slices")
        self.theta = np.array(theta, dtype=np.float64)  # a copy: the caller's array is never stepped
        self.seed, self.sigma, self.population = seed, sigma, population
        self.mirrored, self.weight_decay = mirrored, weight_decay
        self.optimizer = optimizer if optimizer is not None else SGD()
        self.layer_slices, self.update = layer_slices, update
        self.stale = np.zeros_like(self.theta)  # update="authors": each layer's last gradient

    def ask(self, generation: int) -> np.ndarray:
        """The generation's perturbations eps, shape (population, P); member i is evaluated
        at theta + sigma * eps[i]. Each (pair of) member(s) has its own random stream."""
        p = self.theta.size
        if self.mirrored:
            half = [seeding.rng(self.seed, generation, j, seeding.PERTURBATION).standard_normal(p)
                    for j in range(self.population // 2)]
            eps = np.empty((self.population, p))
            eps[0::2] = half
            eps[1::2] = -eps[0::2]
        else:
            eps = np.stack([seeding.rng(self.seed, generation, i, seeding.PERTURBATION).standard_normal(p)
                            for i in range(self.population)])
        if self.update != "full":
            self.drawn = self.layer_mask(generation)
            eps[:, ~self.drawn] = 0.0
        return eps

    def layer_mask(self, generation: int) -> np.ndarray:
        """The parameters of the generation's randomly drawn layer."""
        layer = seeding.rng(self.seed, generation, 0, seeding.LAYER_CHOICE).integers(len(self.layer_slices))
        mask = np.zeros(self.theta.size, dtype=bool)
        mask[self.layer_slices[layer]] = True
        return mask

    def candidates(self, eps: np.ndarray) -> np.ndarray:
        return self.theta[None, :] + self.sigma * eps

    def tell(self, eps: np.ndarray, scores: np.ndarray) -> np.ndarray:
        """Step theta along the score-weighted perturbations; returns the gradient estimate."""
        scores = np.asarray(scores, dtype=np.float64)
        if scores.shape != (eps.shape[0],):
            raise ValueError(f"scores has shape {scores.shape}, expected ({eps.shape[0]},)")
        grad = eps.T @ scores / (eps.shape[0] * self.sigma)
        if self.weight_decay:
            grad = grad - self.weight_decay * self.theta
        if self.update == "authors":  # the drawn layer's entries are replaced; the others keep theirs
            self.stale[self.drawn] = grad[self.drawn]
            grad = self.stale.copy()
        self.theta = self.theta + self.optimizer.step(grad)
        return grad

    def state_dict(self) -> dict:
        return {"theta": self.theta.copy(), "optimizer": self.optimizer.state_dict(), "stale": self.stale.copy()}

    def load_state_dict(self, state: dict) -> None:
        self.theta = np.array(state["theta"])  # a copy, float64 as saved
        # checkpoints written before the optimiser was its own object kept Adam's moments at the top
        self.optimizer.load_state_dict(state.get("optimizer", state))
        if "stale" in state:
            self.stale = np.array(state["stale"])
