"""Every random stream derives from (seed, generation, member, stream).

Deriving each member's stream on its own (instead of drawing a generation's numbers from one
generator in sequence) means adding a member, or splitting the population over workers, never
shifts the numbers any other member sees.
"""

from __future__ import annotations

import numpy as np

# Stream identifiers: never renumber them, or old seeds stop reproducing old runs.
PERTURBATION = 0
ENV_RESET = 1
ACTION_NOISE = 2
LAYER_CHOICE = 3
POLICY_INIT = 4
NOVELTY_MODEL = 5
EVALUATION = 6  # the final centre's evaluation episodes (evaluation_seeds): one set for every run
CENTRE = 2**31 - 1  # the member index used for the centre policy's own streams


def rng(seed: int, generation: int, member: int, stream: int) -> np.random.Generator:
    """A numpy Generator for one (seed, generation, member, stream) cell."""
    return np.random.default_rng(np.random.SeedSequence([seed, generation, member, stream]))


def int_seed(seed: int, generation: int, member: int, stream: int) -> int:
    """A 32-bit integer seed for libraries that take an int (gymnasium resets, torch)."""
    ss = np.random.SeedSequence([seed, generation, member, stream])
    return int(ss.generate_state(1)[0])  # uint32 words, numpy's default


def member_seeds(seed: int, generation: int, members: int, stream: int) -> np.ndarray:
    """Seeds for `members` perturbed members and then the centre (last row)."""
    ids = list(range(members)) + [CENTRE]
    seeds = [int_seed(seed, generation, i, stream) for i in ids]
    return np.array(seeds, dtype=np.int64)


def evaluation_seeds(seed: int, episodes: int) -> np.ndarray:
    """The reset seeds of the K evaluation episodes: from evaluation.seed alone, not the run's seed,
    so every run of a study (any method, any seed) is scored on the same starting states."""
    return np.array([int_seed(seed, 0, i, EVALUATION) for i in range(episodes)], dtype=np.int64)
