"""One generation of novelty-guided ES, readable as the paper's Algorithm 2.

The trainer knows no gymnasium, no Rerun and no file format: it is handed a searcher (ES),
an evaluator (params -> Rollouts), an optional novelty scorer and the reward pressure, and
tells its callbacks what happened each generation.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable, Protocol

import numpy as np

from nsbench import seeding
from nsbench.envs.evaluator import member_seeds
from nsbench.envs.rollout import Rollouts
from nsbench.es import ES, centred_ranks
from nsbench.normalizer import ObsNormalizer
from nsbench.pressure import RewardPressure


class NumericalError(RuntimeError):
    """A NaN/Inf where a run cannot go on (centre return, AE loss): names generation and quantity."""


class Callback(Protocol):
    def on_generation(self, record: "GenerationRecord") -> None: ...


@dataclass
class GenerationRecord:
    """Everything a logger may want about one generation, as plain arrays."""
    generation: int
    metrics: dict
    population: Rollouts
    centre: Rollouts
    novelty: np.ndarray
    archive: np.ndarray | None


@dataclass
class Trainer:
    es: ES
    evaluate: Callable[..., Rollouts]  # evaluator.run
    pressure: RewardPressure
    generations: int
    seed: int
    novelty: object | None = None
    normalizer: ObsNormalizer | None = None
    stochastic: bool = False
    callbacks: list = field(default_factory=list)
    env_steps: int = 0
    history: list = field(default_factory=list)

    def step(self, g: int) -> dict:
        t0 = time.perf_counter()
        es, n = self.es, self.es.population
        eps = es.ask(g)
        params = np.vstack([es.candidates(eps), es.theta[None, :]])  # last row: the centre
        reset_seeds = member_seeds(self.seed, g, n, seeding.ENV_RESET)
        noise_seeds = member_seeds(self.seed, g, n, seeding.ACTION_NOISE) if self.stochastic else None
        if noise_seeds is not None:
            noise_seeds[-1] = -1  # the centre acts with its mean action (its curve is deterministic)
        stats = self.normalizer.stats() if self.normalizer else None
        t_eval = time.perf_counter()
        out = self.evaluate(params, reset_seeds, noise_seeds=noise_seeds, obs_norm=stats,
                            track_obs=self.normalizer is not None)
        t_eval = time.perf_counter() - t_eval
        pop, centre = out.take(slice(0, n)), out.take(slice(n, n + 1))
        centre_return = float(centre.returns[0])
        if not np.isfinite(centre_return):
            raise NumericalError(f"generation {g}: centre return is {centre_return}")

        w = self.pressure.w
        returns = pop.returns.copy()
        if self.novelty is not None:
            nov = np.array(self.novelty.score(pop.behaviors), dtype=np.float64)
        else:
            nov = np.zeros(n)
        # A member whose return or novelty is not finite gets the worst rank in both.
        bad = ~np.isfinite(returns) | ~np.isfinite(nov)
        returns[bad], nov[bad] = -np.inf, -np.inf
        scores = w * centred_ranks(returns) + (1.0 - w) * centred_ranks(nov)
        es.tell(eps, scores)

        model_loss = None
        if self.novelty is not None:
            self.novelty.add(out.behaviors)  # population and centre, as in the authors' runs
            model_loss = self.novelty.update()  # None for scorers without a model (kNN)
            if model_loss is not None and not np.isfinite(model_loss):
                raise NumericalError(f"generation {g}: autoencoder loss is {model_loss}")
        if self.normalizer is not None:
            self.normalizer.update(out.obs_sum, out.obs_sumsq, out.obs_count)
        self.pressure.update(centre_return)
        self.env_steps += int(out.steps.sum())
        finite = pop.returns[np.isfinite(pop.returns)]
        metrics = {
            "generation": g,
            "env_steps": self.env_steps,
            "centre_return": centre_return,
            "centre_steps": int(centre.steps[0]),
            "pop_return_mean": float(finite.mean()) if finite.size else float("nan"),
            "pop_return_max": float(finite.max()) if finite.size else float("nan"),
            "novelty_mean": float(np.mean(nov[~bad])) if self.novelty is not None and (~bad).any() else float("nan"),
            "novelty_max": float(np.max(nov[~bad])) if self.novelty is not None and (~bad).any() else float("nan"),
            "w": w,
            "model_loss": float("nan") if model_loss is None else float(model_loss),
            "nonfinite_members": int(bad.sum()),
            "best_return": self.pressure.best,
            "eval_seconds": t_eval,
            "generation_seconds": time.perf_counter() - t0,
        }
        self.history.append(metrics)
        archive = self.novelty.memory.data if self.novelty is not None else None
        record = GenerationRecord(g, metrics, pop, centre, nov, archive)
        for cb in self.callbacks:
            cb.on_generation(record)
        return metrics

    def run(self) -> list[dict]:
        for g in range(len(self.history), self.generations):
            self.step(g)
        return self.history

    # --- checkpointing -------------------------------------------------------------------
    def state_dict(self) -> dict:
        return {
            "es": self.es.state_dict(),
            "pressure": self.pressure.state_dict(),
            "novelty": self.novelty.state_dict() if self.novelty is not None else None,
            "normalizer": self.normalizer.state_dict() if self.normalizer is not None else None,
            "env_steps": self.env_steps,
            "history": list(self.history),
        }

    def load_state_dict(self, state: dict) -> None:
        self.es.load_state_dict(state["es"])
        self.pressure.load_state_dict(state["pressure"])
        if self.novelty is not None:
            self.novelty.load_state_dict(state["novelty"])
        if self.normalizer is not None:
            self.normalizer.load_state_dict(state["normalizer"])
        self.env_steps = int(state["env_steps"])
        self.history = list(state["history"])  # its length is the next generation
