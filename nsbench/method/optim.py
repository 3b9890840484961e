"""Optimisers for the ES gradient estimate: each turns a gradient into a step for theta.

Injected into the searcher (as optax optimisers are into evosax's), so a new rule is a new
small class here, not a branch in the ES.
"""

from __future__ import annotations

import numpy as np


class SGD:
    """step = lr * grad: the paper's update theta += alpha/(n sigma) sum_i s_i eps_i."""

    def __init__(self, lr: float = 0.01):
        self.lr = lr

    def step(self, grad: np.ndarray) -> np.ndarray:
        return self.lr * grad

    def state_dict(self) -> dict:
        return {}

    def load_state_dict(self, state: dict) -> None:
        pass


class Adam:
    """Adam (Kingma & Ba 2015) on the gradient estimate, bias-corrected."""

    def __init__(self, lr: float = 0.01, betas: tuple[float, float] = (0.9, 0.999), eps: float = 1e-8):
        self.lr, self.betas, self.eps = lr, betas, eps
        self.m = self.v = None
        self.t = 0

    def step(self, grad: np.ndarray) -> np.ndarray:
        b1, b2 = self.betas
        self.t += 1
        self.m = b1 * (0.0 if self.m is None else self.m) + (1 - b1) * grad  # the moments start at zero
        self.v = b2 * (0.0 if self.v is None else self.v) + (1 - b2) * grad**2
        m_hat = self.m / (1 - b1**self.t)
        v_hat = self.v / (1 - b2**self.t)
        return self.lr * m_hat / (np.sqrt(v_hat) + self.eps)

    def state_dict(self) -> dict:
        copy = lambda a: None if a is None else a.copy()  # noqa: E731
        return {"m": copy(self.m), "v": copy(self.v), "t": self.t}

    def load_state_dict(self, state: dict) -> None:
        self.t = int(state["t"])
        self.m = None if state["m"] is None else np.array(state["m"])  # copies
        self.v = None if state["v"] is None else np.array(state["v"])


OPTIMIZERS = {"sgd": SGD, "adam": Adam}
