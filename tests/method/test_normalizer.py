"""Observation normalisation: running mean and std over every observation of every generation,
from the per-member sums the evaluator returns, and a state that resumes it exactly."""

from types import SimpleNamespace

import numpy as np
import torch

from nsbench.method.normalizer import NoNormalizer, ObsNormalizer


def sums(obs_by_member):
    """What the evaluator returns for members' observations: per-member sums, sums of squares, counts."""
    return SimpleNamespace(obs_sum=np.array([o.sum(0) for o in obs_by_member]),
                           obs_sumsq=np.array([(o**2).sum(0) for o in obs_by_member]),
                           obs_count=np.array([len(o) for o in obs_by_member]))


def test_the_statistics_are_every_observations_mean_and_std_plus_eps():
    rng = np.random.default_rng(0)
    norm = ObsNormalizer(3)
    assert norm.stats() is None and norm.count == 0 and norm.eps == 1e-2  # nothing seen: raw observations
    seen = []
    for _ in range(3):  # three generations, members with episodes of different lengths
        members = [rng.normal(5.0, 2.0, size=(int(n), 3)) * [1, 10, 0.1] for n in rng.integers(1, 30, size=4)]
        norm.update(sums(members))
        seen += members
    every = np.concatenate(seen)
    mean, std = norm.stats()
    assert norm.count == len(every)
    np.testing.assert_allclose(mean, every.mean(0), rtol=1e-12)
    np.testing.assert_allclose(std, every.std(0) + 1e-2, rtol=1e-9)


def test_a_constant_observation_has_std_eps_not_nan():
    norm = ObsNormalizer(2, eps=0.5)
    norm.update(sums([np.full((4, 2), 3.0), np.full((2, 2), 3.0)]))
    mean, std = norm.stats()
    np.testing.assert_array_equal(mean, [3.0, 3.0])
    np.testing.assert_array_equal(std, [0.5, 0.5])  # rounding may put var a hair below 0: clipped


def test_the_state_resumes_exactly_from_a_checkpoints_tensors():
    rng = np.random.default_rng(1)
    norm = ObsNormalizer(2)
    norm.update(sums([rng.normal(size=(5, 2))]))
    state = {k: torch.as_tensor(v) if isinstance(v, np.ndarray) else v for k, v in norm.state_dict().items()}
    again = ObsNormalizer(2)
    again.load_state_dict(state)
    more = sums([rng.normal(size=(3, 2)), rng.normal(size=(7, 2))])
    norm.update(more)
    again.update(more)
    for a, b in zip(norm.stats(), again.stats()):
        np.testing.assert_array_equal(a, b)
    assert again.sum.dtype == np.float64 and again.count == norm.count == 15


def test_without_normalisation_nothing_is_tracked():
    off = NoNormalizer()
    off.update(sums([np.ones((2, 2))]))
    assert off.stats() is None and off.state_dict() is None and off.enabled is False
