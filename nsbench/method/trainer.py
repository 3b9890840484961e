"""One generation of novelty-guided ES, readable as the paper's Algorithm 2.

The trainer knows no simulator, no Rerun and no file format: it is handed a searcher (ES),
an evaluator (params -> Rollouts), a novelty scorer (NoNovelty for ES), an observation
normaliser (NoNormalizer when off) and the reward pressure, and tells its callbacks what
happened each generation.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable, Protocol

import numpy as np

from nsbench.core import seeding
from nsbench.core.metrics import summarize
from nsbench.core.records import GenerationRecord, Rollouts
from nsbench.method.es import ES
from nsbench.method.normalizer import NoNormalizer
from nsbench.method.pressure import RewardPressure
from nsbench.method.shaping import centred_ranks, combine_ranks
from nsbench.novelty.base import NoNovelty, NoveltyScorer


class NumericalError(RuntimeError):
    """A NaN/Inf where a run cannot go on (centre return, AE loss): names generation and quantity."""


class Callback(Protocol):
    def on_generation(self, record: GenerationRecord) -> None: ...


def _finite(g: int, what: str, value):
    if value is not None and not np.isfinite(value):
        raise NumericalError(f"generation {g}: {what} is {value}")
    return value


@dataclass
class Pending:
    """A generation between ask and tell: the evaluator's arguments and what tell needs back."""
    generation: int
    t0: float
    eps: np.ndarray
    args: tuple      # (params (m, P), reset_seeds (m,))
    kwargs: dict     # noise_seeds, obs_norm, track_obs, generation, keep_qpos


CENTRE_EVALS = ("with_population", "after_update")
_NOT_TRAINED = object()


@dataclass
class Updated:
    """centre_eval=after_update: a generation whose ES step is taken, waiting for its centre's episode."""
    pending: Pending
    pop: Rollouts
    novelty: np.ndarray | None
    bad: np.ndarray
    w: float
    t_eval: float


@dataclass
class Trainer:
    es: ES
    evaluate: Callable[..., Rollouts]  # evaluator.run
    pressure: RewardPressure
    generations: int
    seed: int
    scorer: NoveltyScorer = field(default_factory=NoNovelty)
    normalizer: object = field(default_factory=NoNormalizer)
    stochastic: bool = False
    centre_action: str = "mean"  # "sample": the centre's episode samples its actions, as the authors logged it
    ranks: Callable = centred_ranks  # or the authors' tie rule (shaping.authors_centred_ranks)
    centre_eval: str = "with_population"  # or "after_update": the authors' order (CENTRE_EVALS)
    callbacks: list = field(default_factory=list)
    env_steps: int = 0
    history: list = field(default_factory=list)
    _updated: "Updated | None" = field(default=None, repr=False)

    @property
    def after_update(self) -> bool:
        return self.centre_eval == "after_update"

    def step(self, g: int) -> dict:
        pending = self.ask(g)
        t = time.perf_counter()
        out = self.evaluate(*pending.args, **pending.kwargs)
        metrics = self.tell(pending, out, time.perf_counter() - t)
        if self.after_update:  # the updated centre's own episode, then the generation's bookkeeping
            centre = self.ask_centre()
            t = time.perf_counter()
            out = self.evaluate(*centre.args, **centre.kwargs)
            metrics = self.tell_centre(centre, out, time.perf_counter() - t)
        return metrics

    def ask(self, g: int) -> "Pending":
        """Generation g's episodes to run: every member's (theta + sigma eps_i) and, with
        centre_eval=with_population, the centre's (the last row), each with its own seeds. A fleet
        (fleet.py) runs many runs' episodes in one evaluator call between ask and tell."""
        t0 = time.perf_counter()
        eps = self.es.ask(g)                                        # eps_i ~ N(0, I), mirrored
        n = self.es.population
        params = self.es.candidates(eps)
        rows = slice(0, n) if self.after_update else slice(0, n + 1)
        if not self.after_update:
            params = np.vstack([params, self.es.theta[None, :]])
        reset_seeds, noise_seeds = self._seeds(g)
        kwargs = dict(noise_seeds=None if noise_seeds is None else noise_seeds[rows], obs_norm=self.normalizer.stats(),
                      track_obs=self.normalizer.enabled, generation=g,
                      **({"keep_qpos": True} if self._wants_qpos(g) else {}))
        return Pending(g, t0, eps, (params, reset_seeds[rows]), kwargs)

    def _seeds(self, g: int, centre_only: bool = False):
        """Generation g's reset and action-noise seeds: every member's and the centre's (last), or
        the centre's alone (its episode after the update)."""
        n = self.es.population
        if centre_only:
            seeds = lambda stream: np.array([seeding.int_seed(self.seed, g, seeding.CENTRE, stream)])  # noqa: E731
        else:
            seeds = lambda stream: seeding.member_seeds(self.seed, g, n, stream)  # noqa: E731
        reset_seeds, noise_seeds = seeds(seeding.ENV_RESET), None
        if self.stochastic:
            noise_seeds = seeds(seeding.ACTION_NOISE)
            if self.centre_action == "mean":
                noise_seeds[-1] = -1  # the centre acts with its mean action (its curve is deterministic)
        return reset_seeds, noise_seeds

    def tell(self, pending: "Pending", out: Rollouts, t_eval: float, scored: tuple | None = None) -> dict | None:
        """The rest of generation g, given its episodes. scored: (novelty, loss) when the
        scorer's step was taken already (a fleet takes all its runs' together, novelty/together.py).
        With centre_eval=after_update this ends at the ES step (returns None): the generation ends
        in tell_centre, once the updated centre has run (ask_centre)."""
        g, eps = pending.generation, pending.eps
        pop, centre = out.split(self.es.population)
        if not self.after_update:
            centre_return = _finite(g, "centre return", float(centre.returns[0]))
        novelty, loss = scored or self.novelty_step(out)
        w = self.pressure.w
        scores, bad = combine_ranks(pop.returns, novelty, w, self.ranks)  # s_i = w rank(F_i) + (1-w) rank(N_i)
        if bad.all():  # every member tied at the worst rank: an update would step on nothing but noise
            raise NumericalError(f"generation {g}: every one of the {bad.size} members' returns or novelty is NaN/Inf")
        self.es.tell(eps, scores)                                   # theta += alpha/(n sigma) sum s_i eps_i
        self.normalizer.update(out)
        self.env_steps += int(out.steps.sum())
        if self.after_update:
            self._updated = Updated(pending, pop, novelty, bad, w, t_eval)
            return None
        loss = _finite(g, "autoencoder loss", loss)
        self.pressure.update(centre_return)                         # adapt w
        return self._finish(pending, pop, centre, novelty, bad, w, loss, t_eval)

    def ask_centre(self) -> "Pending":
        """centre_eval=after_update: the episode of the centre the generation's update produced
        (with the centre's seeds of that generation)."""
        g = self._updated.pending.generation
        reset_seeds, noise_seeds = self._seeds(g, centre_only=True)
        kwargs = dict(noise_seeds=noise_seeds, obs_norm=self.normalizer.stats(),
                      track_obs=self.normalizer.enabled, generation=g,
                      **({"keep_qpos": True} if self._wants_qpos(g) else {}))
        return Pending(g, time.perf_counter(), None, (self.es.theta[None, :].copy(), reset_seeds), kwargs)

    def tell_centre(self, pending: "Pending", out: Rollouts, t_eval: float, loss=_NOT_TRAINED) -> dict:
        """The authors' order (es_trainer.py run_epoch at 612a1c7): the updated centre's return is
        the generation's logged score and sets w; its behaviour enters the archive, then the model
        trains, before the next generation is scored. loss: the model's step when a fleet took it."""
        done, self._updated = self._updated, None
        g = done.pending.generation
        centre_return = _finite(g, "centre return", float(out.returns[0]))
        if loss is _NOT_TRAINED:
            self.scorer.add(out.behaviors, centre=True, steps=out.steps)
            loss = self.scorer.update()
        loss = _finite(g, "autoencoder loss", loss)
        self.normalizer.update(out)
        self.env_steps += int(out.steps.sum())
        self.pressure.update(centre_return)                         # adapt w
        return self._finish(done.pending, done.pop, out, done.novelty, done.bad, done.w, loss,
                            done.t_eval + t_eval)

    def _finish(self, pending, pop, centre, novelty, bad, w, loss, t_eval) -> dict:
        g = pending.generation
        metrics = summarize(g, self.env_steps, centre, pop.returns, novelty if self.scorer.enabled else None,
                            bad, w, loss, self.pressure.best, t_eval, time.perf_counter() - pending.t0)
        self.history.append(metrics)
        record = GenerationRecord(g, metrics, pop, centre, novelty, self.scorer.archive_data())
        for cb in self.callbacks:
            cb.on_generation(record)
        return metrics

    def evaluate_centre(self, reset_seeds) -> np.ndarray:
        """The centre's returns on fixed episodes, one per reset seed, acting with its mean action
        and the observation statistics it ended with (frozen): the final-performance estimate a
        confirmatory study declares (evaluation.episodes), apart from the noisy episode per generation."""
        k = len(reset_seeds)
        params = np.repeat(self.es.theta[None, :], k, axis=0)
        noise = np.full(k, -1, dtype=np.int64) if self.stochastic else None
        out = self.evaluate(params, np.asarray(reset_seeds, dtype=np.int64), noise_seeds=noise,
                            obs_norm=self.normalizer.stats(), track_obs=False, generation=len(self.history))
        return np.asarray(out.returns[:k], dtype=np.float64)

    def novelty_step(self, out: Rollouts) -> tuple:
        """The scorer's part of a generation, which needs nothing from the ES step: score the
        population against the archive, archive population and centre, train the AE. With
        centre_eval=after_update the members only: the centre is added, and the model trains,
        in tell_centre."""
        members, steps = self.population_behaviors(out)
        novelty = self.scorer.score(members, steps=steps)            # N_i against the archive
        if self.after_update:
            self.scorer.add(out.behaviors, centre=False, steps=out.steps)
            return novelty, None
        self.scorer.add(out.behaviors, steps=out.steps)              # archive: population and centre
        return novelty, self.scorer.update()                         # the AE's training step (None: no model)

    def population_behaviors(self, out: Rollouts) -> tuple[np.ndarray, np.ndarray]:
        """The members' behaviours and episode lengths (the centre's row left out)."""
        return out.behaviors[: self.es.population], out.steps[: self.es.population]

    def _wants_qpos(self, g: int) -> bool:
        """A callback with wants_qpos(g) true (the recorder's 3-D replay) gets every member's
        joint positions at every step of generation g in record.population.qpos."""
        return any(getattr(cb, "wants_qpos", None) and cb.wants_qpos(g) for cb in self.callbacks)

    def run(self) -> list[dict]:
        for g in range(len(self.history), self.generations):
            self.step(g)
        return self.history

    # --- checkpointing -------------------------------------------------------------------
    def state_dict(self) -> dict:
        return {
            "es": self.es.state_dict(),
            "pressure": self.pressure.state_dict(),
            "novelty": self.scorer.state_dict(),
            "normalizer": self.normalizer.state_dict(),
            "env_steps": self.env_steps,
            "history": list(self.history),
        }

    def load_state_dict(self, state: dict) -> None:
        self.es.load_state_dict(state["es"])
        self.pressure.load_state_dict(state["pressure"])
        self.scorer.load_state_dict(state["novelty"])
        self.normalizer.load_state_dict(state["normalizer"])
        self.env_steps = int(state["env_steps"])
        self.history = list(state["history"])  # its length is the next generation
