"""Many runs' novelty in one call per kind: how a fleet's runs (fleet.py) score and train.

Why: a fleet of 100 AE runs takes 500 small Adam steps per generation one run at a time, a
third of whose time on a CPU is torch's per-call overhead (on a GPU, launch latency); stacked,
they are 5 steps.
Scorers are grouped by their batch_key (kind, architecture, options, archive length: what the
stacked arithmetic needs equal); a class with batch_key has score_many and update_many, which
each group runs through. A scorer without a key runs alone: NoNovelty, and kNN, whose scoring is one matmul per run
already (stacking 100 archives copied more than it saved: README, launcher=fleet). Each run's
numbers are those it has alone, bit for bit (tests/novelty/test_together.py).
"""

from __future__ import annotations

import numpy as np


def score_together(scorers: list, behaviors: list[np.ndarray], steps: list | None = None) -> list[np.ndarray]:
    """scorers[i].score(behaviors[i], steps[i]) for every i, each batchable group in one call
    (steps: each row's episode length, which only a scorer that runs alone reads)."""
    out = [None] * len(scorers)
    steps = steps or [None] * len(scorers)
    for cls, idx in _groups(scorers, lambda s, i: s.batch_key(behaviors[i])):
        if cls is None:
            out[idx[0]] = scorers[idx[0]].score(behaviors[idx[0]], steps=steps[idx[0]])
            continue
        for i, novelty in zip(idx, cls.score_many([scorers[i] for i in idx], [behaviors[i] for i in idx])):
            out[i] = novelty
    return out


def update_together(scorers: list) -> list[float | None]:
    """scorers[i].update() for every i (after each one's add), each batchable group in one call."""
    out = [None] * len(scorers)
    for cls, idx in _groups(scorers, lambda s, i: s.batch_key()):
        if cls is None:
            out[idx[0]] = scorers[idx[0]].update()
            continue
        for i, loss in zip(idx, cls.update_many([scorers[i] for i in idx])):
            out[i] = loss
    return out


def _groups(scorers: list, key) -> list[tuple[type | None, list[int]]]:
    """(class, indices) per group of equal keys; (None, [i]) for each scorer without a key."""
    groups, alone = {}, []
    for i, s in enumerate(scorers):
        k = key(s, i) if hasattr(s, "batch_key") else None
        if k is None:
            alone.append((None, [i]))
        else:
            groups.setdefault((type(s), k), []).append(i)
    return [(cls, idx) for (cls, _), idx in groups.items()] + alone


def step_together(scorers: list, populations: list[np.ndarray], generations: list[np.ndarray],
                  population_steps: list | None = None, generation_steps: list | None = None) -> list[tuple]:
    """Each scorer's part of a generation (as Trainer.novelty_step takes it alone): its
    population's novelty against its archive, then the generation (population and centre)
    archived, then its model trained. (novelty, loss) per scorer. The steps: each row's
    episode length (Rollouts.steps), for the scorers that read it."""
    novelty = score_together(scorers, populations, population_steps)
    for scorer, rows, steps in zip(scorers, generations, generation_steps or [None] * len(scorers)):
        scorer.add(rows, steps=steps)
    return list(zip(novelty, update_together(scorers)))
