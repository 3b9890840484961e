"""Random streams: every member, the centre, every stream and every generation get their own
seeds, so no two episodes of a run share their start or their action noise by accident."""

import numpy as np

from nsbench.core import seeding
from nsbench.method.es import ES
from nsbench.method.pressure import RewardPressure
from nsbench.method.trainer import Trainer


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


def _seed_recorder():
    """An evaluator that notes each call's (reset seeds, noise seeds): the list, and the evaluator."""
    from tests.method.test_trainer import _fake_eval

    seen = []

    def evaluate(params, reset_seeds, noise_seeds=None, **kw):
        seen.append((np.asarray(reset_seeds).copy(), np.asarray(noise_seeds).copy()))
        return _fake_eval(lambda m: np.arange(m, dtype=float))(params, reset_seeds)

    return seen, evaluate


def test_the_trainer_gives_each_episode_its_own_reset_and_noise_seeds():
    """Mirrored members share their perturbation (+eps, -eps), never their episode's start or noise."""
    seen, evaluate = _seed_recorder()
    es = ES(np.zeros(3), seed=0, population=6)
    Trainer(es=es, evaluate=evaluate, pressure=RewardPressure(), generations=3, seed=0, stochastic=True,
            centre_action="sample").run()
    resets = np.concatenate([r for r, _ in seen])
    noises = np.concatenate([n for _, n in seen])
    assert len(set(resets.tolist())) == resets.size == 3 * 7
    assert len(set(noises.tolist())) == noises.size
    assert not set(resets.tolist()) & set(noises.tolist())


def test_stream_numbers_never_move_so_old_seeds_reproduce_old_runs():
    assert (seeding.PERTURBATION, seeding.ENV_RESET, seeding.ACTION_NOISE, seeding.LAYER_CHOICE,
            seeding.POLICY_INIT, seeding.NOVELTY_MODEL, seeding.CENTRE) == (0, 1, 2, 3, 4, 5, 2**31 - 1)


def test_every_stream_is_numpys_seed_sequence_of_its_cell():
    cell = (11, 3, 7, seeding.ACTION_NOISE)
    want = np.random.default_rng(np.random.SeedSequence(list(cell))).normal(size=4)
    np.testing.assert_array_equal(seeding.rng(*cell).normal(size=4), want)
    assert seeding.int_seed(*cell) == int(np.random.SeedSequence(list(cell)).generate_state(1, dtype=np.uint32)[0])
    s = seeding.member_seeds(11, 3, 4, seeding.ACTION_NOISE)
    assert s.dtype == np.int64
    assert s.tolist() == [seeding.int_seed(11, 3, i, seeding.ACTION_NOISE) for i in (0, 1, 2, 3, seeding.CENTRE)]


def test_after_the_update_the_centre_keeps_its_own_seeds():
    """centre_eval=after_update (the authors' order) runs the centre alone after the step: its
    episode gets the centre's seeds, as it does beside the population, never member 0's."""
    seen, evaluate = _seed_recorder()
    es = ES(np.zeros(3), seed=0, population=6)
    Trainer(es=es, evaluate=evaluate, pressure=RewardPressure(), generations=2, seed=0, stochastic=True,
            centre_action="sample", centre_eval="after_update").run()
    centre_runs = [(r, n) for r, n in seen if r.size == 1]
    assert centre_runs
    for g, (r, n) in enumerate(centre_runs):
        want = seeding.member_seeds(0, g, 6, seeding.ENV_RESET)
        assert r[0] == want[-1] and r[0] != want[0]
        assert n[0] == seeding.member_seeds(0, g, 6, seeding.ACTION_NOISE)[-1]
