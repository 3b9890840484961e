"""The GRU sequence autoencoder (novelty=seq_ae): it learns what it sees, masks what an ended
episode did not do, and its real points are the evaluator's."""

import numpy as np
import pytest

from nsbench.novelty.sequence import SeqAENovelty

L, D = 10, 2  # points, values per point


def trained_on(behaviour, steps=None, generations=40, **over):
    nov = SeqAENovelty(L * D, points=L, horizon=100, hidden=16, archive_size=200, batch_size=50,
                       steps_per_generation=10, lr=0.01, seed=0, **over)
    rng = np.random.default_rng(0)
    errors = []
    for _ in range(generations):
        errors.append(float(nov.score(behaviour, steps)[0]))
        rows = behaviour + rng.normal(scale=0.01, size=(50, L * D))
        nov.add(rows, steps=None if steps is None else np.repeat(steps, 50))
        nov.update()
    return nov, errors


def path(points=L):
    t = np.linspace(0, 1, points)
    return np.column_stack([t, np.sin(3 * t)]).reshape(1, -1)


def test_the_error_on_a_repeated_behaviour_falls_and_stays_below_a_new_ones():
    nov, errors = trained_on(path())
    assert errors[-1] < 0.1 * errors[0]
    unseen = nov.score(path()[:, ::-1] + 1.0)[0]  # the same path backwards, shifted
    assert errors[-1] < 0.1 * unseen


def test_the_points_after_an_episodes_end_change_nothing():
    """An episode that ended at step 35 of 100 has 4 real points (samples at 10, 20, 30, and 40,
    which recorded where it ended); whatever the rest hold, its novelty, and what the model
    learns from it, are the same."""
    nov, _ = trained_on(path(), steps=np.array([35]), generations=5)
    b = path()
    other = b.copy()
    other[0, 4 * D:] = 123.0
    assert nov.real_points(1, np.array([35]))[0] == 4
    np.testing.assert_array_equal(nov.score(b, np.array([35])), nov.score(other, np.array([35])))
    assert nov.score(b)[0] != nov.score(other)[0]  # read as full-length, the held points count
    first, second = (SeqAENovelty(L * D, points=L, horizon=100, hidden=8, seed=1) for _ in range(2))
    first.add(np.repeat(b, 20, axis=0), steps=np.full(20, 35))
    second.add(np.repeat(other, 20, axis=0), steps=np.full(20, 35))
    assert first.update() == second.update()
    np.testing.assert_array_equal(first.score(path(), np.array([100])), second.score(path(), np.array([100])))


def test_the_error_is_per_real_point_so_short_and_full_episodes_compare():
    nov = SeqAENovelty(L * D, points=L, horizon=100, hidden=8, seed=0)
    b = np.zeros((1, L * D))  # an untrained model: its per-step error on zeros is roughly constant
    short, full = nov.score(b, np.array([20]))[0], nov.score(b, np.array([100]))[0]
    assert 0.6 < short / full < 1.7  # a sum over points (or a mean over all L) would differ by 5


def test_fixed_lengths_read_every_point_as_the_mlp_autoencoder_does():
    nov = SeqAENovelty(L * D, points=L, horizon=100, hidden=8, lengths="fixed", seed=0)
    assert list(nov.real_points(3, np.array([1, 35, 100]))) == [L, L, L]
    episode = SeqAENovelty(L * D, points=L, horizon=100, hidden=8, seed=0)
    assert list(episode.real_points(4, np.array([1, 10, 11, 100]))) == [1, 1, 2, L]


def test_real_points_match_what_the_evaluator_recorded():
    """Hopper members that fall: the BC's points from real_points on hold the last position
    (envs/evaluator.py), and the one before does not repeat it."""
    from nsbench.build import make_evaluator, make_scorer
    from tests.helpers import smoke_config

    cfg = smoke_config(env="hopper", method="ns_seq_ae", **{"behavior.length": 20, "env.max_episode_steps": 200})
    evaluator = make_evaluator(cfg)
    params = np.random.default_rng(0).normal(scale=0.5, size=(8, evaluator.policy.n_params))
    out = evaluator.run(params, reset_seeds=np.arange(8))
    scorer = make_scorer(cfg, evaluator.behavior_dim)
    points = scorer.real_points(8, out.steps)
    ended = out.steps < 200
    assert ended.any() and (points[ended] < 20).all()
    for row, n in zip(out.behaviors.reshape(8, 20, -1), points):
        assert (row[n:] == row[n - 1]).all()
        if 1 < n < 20:
            assert (row[n - 2] != row[n - 1]).any()


def test_a_checkpoint_resumes_training_bit_for_bit():
    nov, _ = trained_on(path(), steps=np.array([35]), generations=3)
    clone = SeqAENovelty(L * D, points=L, horizon=100, hidden=16, archive_size=200, batch_size=50,
                         steps_per_generation=10, lr=0.01, seed=99)
    clone.load_state_dict(nov.state_dict())
    assert nov.update() == clone.update()
    np.testing.assert_array_equal(nov.score(path()), clone.score(path()))
    np.testing.assert_array_equal(nov.archive_data(), clone.archive_data())


def test_online_keeps_one_generation_and_nothing_older():
    from nsbench.build import make_scorer
    from tests.helpers import smoke_config

    cfg = smoke_config(method="nsr_seq_ae", **{"novelty.buffer": "online", "es.population": 6})
    scorer = make_scorer(cfg, 2 * cfg["behavior"]["length"])
    for g in range(3):
        scorer.add(np.full((7, scorer.dim), float(g)))
    np.testing.assert_array_equal(scorer.archive_data(), np.full((7, scorer.dim), 2.0))


@pytest.mark.parametrize("bad,match", [({"lengths": "ragged"}, "lengths='ragged'"), ({"dim": 21}, "dim=21")])
def test_bad_options_are_refused_naming_the_value(bad, match):
    args = {"dim": L * D, "points": L, "horizon": 100, **bad}
    with pytest.raises(ValueError, match=match):
        SeqAENovelty(**args)
