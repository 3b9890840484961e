"""The policy: an MLP (default 2x64 tanh) whose weights live in one flat vector.

ES perturbs flat vectors, so the policy is only a recipe to unflatten a batch of them into
stacked weight matrices and run the whole population's forward pass as one batched matmul.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class MLPPolicy:
    obs_dim: int
    act_dim: int
    act_low: np.ndarray
    act_high: np.ndarray
    hidden: tuple[int, ...] = (64, 64)
    stochastic: bool = False  # Gaussian head: mean and softplus std (the authors' variant)

    @property
    def out_dim(self) -> int:
        return self.act_dim * (2 if self.stochastic else 1)

    @property
    def layer_shapes(self) -> list[tuple[int, int]]:
        sizes = [self.obs_dim, *self.hidden, self.out_dim]
        return [(sizes[i + 1], sizes[i]) for i in range(len(sizes) - 1)]

    @property
    def layer_slices(self) -> list[slice]:
        """Slice of the flat vector holding each layer's weights and bias (for layer-wise ES)."""
        slices, start = [], 0
        for out, inp in self.layer_shapes:
            size = out * inp + out
            slices.append(slice(start, start + size))
            start += size
        return slices

    @property
    def n_params(self) -> int:
        return self.layer_slices[-1].stop

    def init_params(self, rng: np.random.Generator) -> np.ndarray:
        """torch.nn.Linear's default: U(-1/sqrt(fan_in), 1/sqrt(fan_in)) for weights and biases."""
        parts = []
        for out, inp in self.layer_shapes:
            bound = 1.0 / np.sqrt(inp)
            parts.append(rng.uniform(-bound, bound, size=out * inp + out))
        return np.concatenate(parts)

    def unflatten(self, params: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """(m, P) flat vectors -> per layer (W (m, out, in), b (m, out)), as float32 views.

        The forward pass runs in float32, as a default torch network would: the stacked
        weights are read every control step, and half the bytes is a markedly faster forward pass."""
        params = np.atleast_2d(params).astype(np.float32)
        layers = []
        for (out, inp), sl in zip(self.layer_shapes, self.layer_slices):
            block = params[:, sl]
            layers.append((block[:, : out * inp].reshape(-1, out, inp), block[:, out * inp :]))
        return layers

    def forward(self, layers, obs: np.ndarray) -> np.ndarray:
        """Raw network output for m observations (m, obs_dim), one per member."""
        h = obs.astype(np.float32)
        for i, (w, b) in enumerate(layers):
            h = np.matmul(w, h[:, :, None])[:, :, 0] + b
            if i < len(layers) - 1:
                h = np.tanh(h)
        return h

    def act(self, layers, obs: np.ndarray, noise: np.ndarray | None = None) -> np.ndarray:
        """Actions clipped to the action box; `noise` (m, act_dim) samples the Gaussian head."""
        out = self.forward(layers, obs).astype(np.float64)
        mean = out[:, : self.act_dim]
        if self.stochastic and noise is not None:
            std = np.logaddexp(0.0, out[:, self.act_dim :])  # softplus
            mean = mean + std * noise
        return np.clip(mean, self.act_low, self.act_high)
