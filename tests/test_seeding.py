"""Random streams: every member, the centre, every stream and every generation get their own
seeds, so no two episodes of a run share their start or their action noise by accident."""

import numpy as np

from nsbench import seeding
from nsbench.es import ES
from nsbench.pressure import RewardPressure
from nsbench.trainer import Trainer


def test_member_seeds_are_distinct_across_members_centre_streams_and_generations():
    n, generations = 50, 20
    seen = {}
    for g in range(generations):
        for stream in (seeding.ENV_RESET, seeding.ACTION_NOISE):
            s = seeding.member_seeds(7, g, n, stream)
            assert s.shape == (n + 1,)
            for i, value in enumerate(s.tolist()):
                assert value not in seen, f"(g={g}, stream={stream}, member={i}) repeats {seen.get(value)}"
                seen[value] = (g, stream, i)
    assert len(seen) == generations * 2 * (n + 1)


def test_the_same_cell_gives_the_same_seed_and_another_seed_another():
    a = seeding.member_seeds(3, 5, 10, seeding.ENV_RESET)
    assert np.array_equal(a, seeding.member_seeds(3, 5, 10, seeding.ENV_RESET))
    assert not set(a.tolist()) & set(seeding.member_seeds(4, 5, 10, seeding.ENV_RESET).tolist())
    # adding members never shifts the seeds the others get
    assert np.array_equal(seeding.member_seeds(3, 5, 12, seeding.ENV_RESET)[:10], a[:10])


def test_the_trainer_gives_each_episode_its_own_reset_and_noise_seeds():
    """Mirrored members share their perturbation (+eps, -eps), never their episode's start or noise."""
    seen = []

    def evaluate(params, reset_seeds, noise_seeds=None, **kw):
        from tests.test_trainer import _fake_eval

        seen.append((np.asarray(reset_seeds).copy(), np.asarray(noise_seeds).copy()))
        return _fake_eval(lambda m: np.arange(m, dtype=float))(params, reset_seeds)

    es = ES(np.zeros(3), seed=0, population=6)
    Trainer(es=es, evaluate=evaluate, pressure=RewardPressure(), generations=3, seed=0, stochastic=True,
            centre_action="sample").run()
    resets = np.concatenate([r for r, _ in seen])
    noises = np.concatenate([n for _, n in seen])
    assert len(set(resets.tolist())) == resets.size == 3 * 7
    assert len(set(noises.tolist())) == noises.size
    assert not set(resets.tolist()) & set(noises.tolist())
