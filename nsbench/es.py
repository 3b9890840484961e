"""Evolution Strategies over a flat parameter vector: ask for perturbations, tell scores.

The searcher knows nothing of environments or novelty: it is handed one score per
perturbation (already combined from reward and novelty ranks) and takes one step.
"""

from __future__ import annotations

import numpy as np
from scipy.stats import rankdata

from nsbench import seeding


def centred_ranks(x: np.ndarray) -> np.ndarray:
    """Ranks scaled to [-0.5, 0.5]; ties share their average rank, so an all-equal input
    (e.g. novelty against an empty archive) gives all zeros and no update."""
    x = np.asarray(x, dtype=np.float64)
    if x.size < 2:
        return np.zeros_like(x)
    return (rankdata(x, method="average") - 1.0) / (x.size - 1) - 0.5


class ES:
    """theta_{k+1} = theta_k + lr/(n sigma) * sum_i s_i eps_i (SGD), or the same gradient
    through Adam; mirrored pairs +eps/-eps by default."""

    def __init__(
        self,
        theta: np.ndarray,
        *,
        seed: int,
        sigma: float = 0.1,
        lr: float = 0.01,
        population: int = 50,
        mirrored: bool = True,
        optimizer: str = "sgd",
        weight_decay: float = 0.0,
        layer_slices: list[slice] | None = None,
        layerwise: bool = False,
        adam_betas: tuple[float, float] = (0.9, 0.999),
        adam_eps: float = 1e-8,
    ):
        if optimizer not in ("sgd", "adam"):
            raise ValueError(f"optimizer={optimizer!r}: allowed are 'sgd', 'adam'")
        if mirrored and population % 2:
            raise ValueError(f"population={population}: mirrored sampling needs an even population")
        if layerwise and not layer_slices:
            raise ValueError("layerwise=True needs the policy's layer slices")
        self.theta = np.asarray(theta, dtype=np.float64).copy()
        self.seed, self.sigma, self.lr, self.population = seed, sigma, lr, population
        self.mirrored, self.optimizer, self.weight_decay = mirrored, optimizer, weight_decay
        self.layer_slices, self.layerwise = layer_slices, layerwise
        self.betas, self.adam_eps = adam_betas, adam_eps
        self.m = np.zeros_like(self.theta)
        self.v = np.zeros_like(self.theta)
        self.t = 0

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
        if self.layerwise:
            layer = seeding.rng(self.seed, generation, 0, seeding.LAYER_CHOICE).integers(len(self.layer_slices))
            mask = np.zeros(p, dtype=bool)
            mask[self.layer_slices[layer]] = True
            eps[:, ~mask] = 0.0
        return eps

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
        if self.optimizer == "sgd":
            step = self.lr * grad
        else:
            b1, b2 = self.betas
            self.t += 1
            self.m = b1 * self.m + (1 - b1) * grad
            self.v = b2 * self.v + (1 - b2) * grad**2
            m_hat = self.m / (1 - b1**self.t)
            v_hat = self.v / (1 - b2**self.t)
            step = self.lr * m_hat / (np.sqrt(v_hat) + self.adam_eps)
        self.theta = self.theta + step
        return grad

    def state_dict(self) -> dict:
        return {"theta": self.theta.copy(), "m": self.m.copy(), "v": self.v.copy(), "t": self.t}

    def load_state_dict(self, state: dict) -> None:
        self.theta = np.asarray(state["theta"], dtype=np.float64).copy()
        self.m = np.asarray(state["m"], dtype=np.float64).copy()
        self.v = np.asarray(state["v"], dtype=np.float64).copy()
        self.t = int(state["t"])
