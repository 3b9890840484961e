"""The GRU sequence autoencoder (novelty=seq_ae): it learns what it sees, masks what an ended
episode did not do, and its real points are the evaluator's."""

import numpy as np
import pytest

from nsbench.envs.behaviors import sample_steps
from nsbench.novelty.sequence import SeqAENovelty

L, D = 10, 2  # points, values per point
SAMPLES = sample_steps(100, L)  # the steps the L points are taken at, in a 100-step episode


def trained_on(behaviour, steps=None, generations=40, **over):
    nov = SeqAENovelty(L * D, SAMPLES, hidden=16, archive_size=200, batch_size=50,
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
    first, second = (SeqAENovelty(L * D, SAMPLES, hidden=8, seed=1) for _ in range(2))
    first.add(np.repeat(b, 20, axis=0), steps=np.full(20, 35))
    second.add(np.repeat(other, 20, axis=0), steps=np.full(20, 35))
    assert first.update() == second.update()
    np.testing.assert_array_equal(first.score(path(), np.array([100])), second.score(path(), np.array([100])))


def test_the_error_is_per_real_point_so_short_and_full_episodes_compare():
    nov = SeqAENovelty(L * D, SAMPLES, hidden=8, seed=0)
    b = np.zeros((1, L * D))  # an untrained model: its per-step error on zeros is roughly constant
    short, full = nov.score(b, np.array([20]))[0], nov.score(b, np.array([100]))[0]
    assert 0.6 < short / full < 1.7  # a sum over points (or a mean over all L) would differ by 5


def test_fixed_lengths_read_every_point_as_the_mlp_autoencoder_does():
    nov = SeqAENovelty(L * D, SAMPLES, hidden=8, lengths="fixed", seed=0)
    assert list(nov.real_points(3, np.array([1, 35, 100]))) == [L, L, L]
    episode = SeqAENovelty(L * D, SAMPLES, hidden=8, seed=0)
    assert list(episode.real_points(4, np.array([1, 10, 11, 100]))) == [1, 1, 2, L]


def test_real_points_match_what_the_evaluator_recorded():
    """Hopper members that fall: the BC's points from real_points on hold the last position
    (envs/evaluator.py), and the one before does not repeat it."""
    from nsbench.run.build import make_evaluator, make_scorer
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
    clone = SeqAENovelty(L * D, SAMPLES, hidden=16, archive_size=200, batch_size=50,
                         steps_per_generation=10, lr=0.01, seed=99)
    clone.load_state_dict(nov.state_dict())
    assert nov.update() == clone.update()
    np.testing.assert_array_equal(nov.score(path()), clone.score(path()))
    np.testing.assert_array_equal(nov.archive_data(), clone.archive_data())


def test_online_keeps_one_generation_and_nothing_older():
    from nsbench.run.build import make_scorer
    from tests.helpers import smoke_config

    cfg = smoke_config(method="nsr_seq_ae", **{"novelty.buffer": "online", "es.population": 6})
    scorer = make_scorer(cfg, 2 * cfg["behavior"]["length"])
    for g in range(3):
        scorer.add(np.full((7, scorer.dim), float(g)))
    np.testing.assert_array_equal(scorer.archive_data(), np.full((7, scorer.dim), 2.0))


@pytest.mark.parametrize("bad,match", [
    ({"lengths": "ragged"}, "lengths='ragged': allowed are episode, fixed"),
    ({"dim": 21}, "dim=21: must be a multiple of points=10 (L points of d values each)"),
    ({"steps_per_generation": 0}, "steps_per_generation=0: must be an integer >= 1")])
def test_bad_options_are_refused_naming_the_value(bad, match):
    args = {"dim": L * D, "samples": SAMPLES, **bad}
    with pytest.raises(ValueError, match="^" + match.replace("(", r"\(").replace(")", r"\)") + "$"):
        SeqAENovelty(**args)


def _sigmoid(x):
    return 1.0 / (1.0 + np.exp(-x))


def _gru(gru, inputs, h):
    """torch.nn.GRU's equations (its documentation), one step at a time in numpy: (b, T, in) -> (b, T, H)."""
    w_ih, w_hh = gru.weight_ih_l0.detach().numpy(), gru.weight_hh_l0.detach().numpy()
    b_ih, b_hh = gru.bias_ih_l0.detach().numpy(), gru.bias_hh_l0.detach().numpy()
    out = []
    for t in range(inputs.shape[1]):
        gi, gh = inputs[:, t] @ w_ih.T + b_ih, h @ w_hh.T + b_hh
        (ir, iz, in_), (hr, hz, hn) = np.split(gi, 3, axis=1), np.split(gh, 3, axis=1)
        r, z = _sigmoid(ir + hr), _sigmoid(iz + hz)
        h = (1 - z) * np.tanh(in_ + r * hn) + z * h
        out.append(h)
    return np.stack(out, axis=1)


def test_the_novelty_is_the_squared_error_per_real_point_of_the_encoded_and_decoded_sequence():
    """An independent reading of the model: the encoder's state at each row's last real point is
    the code, the decoder starts from it and is fed it at every step, and the error is summed over
    a point's d values and averaged over the row's real points."""
    nov = SeqAENovelty(L * D, SAMPLES, hidden=5, seed=3)
    rng = np.random.default_rng(1)
    b, steps = rng.normal(size=(4, L * D)), np.array([100, 35, 1, 61])
    seq = b.reshape(4, L, D)
    points = nov.real_points(4, steps)
    assert list(points) == [10, 4, 1, 7]
    m = nov.model
    states = _gru(m.encoder, seq, np.zeros((4, 5)))
    code = states[np.arange(4), points - 1]
    decoded = _gru(m.decoder, np.repeat(code[:, None], L, axis=1), code)
    recon = decoded @ m.readout.weight.detach().numpy().T + m.readout.bias.detach().numpy()
    per_point = ((recon - seq) ** 2).sum(axis=2)
    expected = [per_point[i, :n].mean() for i, n in enumerate(points)]
    np.testing.assert_allclose(nov.score(b, steps), expected, rtol=1e-12)


def test_one_adam_step_at_the_given_rate_on_a_buffer_of_one_behaviour():
    """The loss returned is the buffer's error before the step, and Adam's first step moves every
    parameter with a gradient by the learning rate (its normalised step is +-1)."""
    nov = SeqAENovelty(L * D, SAMPLES, hidden=4, steps_per_generation=1, lr=0.02, seed=0)
    b = path()
    nov.add(b, steps=np.array([35]))
    before = [p.detach().clone() for p in nov.model.parameters()]
    error = nov.score(b, np.array([35]))[0]
    assert nov.update() == pytest.approx(error, rel=1e-12)
    moved = np.concatenate([(p.detach() - q).abs().flatten().numpy() for p, q in zip(nov.model.parameters(), before)])
    assert moved.max() == pytest.approx(0.02, rel=1e-6) and np.median(moved) == pytest.approx(0.02, rel=1e-3)


def test_the_defaults_are_the_configs_and_its_seed_zero():
    from nsbench.config.novelty import SeqAENovelty as Config

    c = Config()
    nov = SeqAENovelty(L * D, SAMPLES)
    assert nov.model.encoder.hidden_size == c.hidden and nov.archive.capacity == c.archive_size
    assert (nov.batch_size, nov.lr, nov.steps_per_generation, nov.lengths) == (
        c.batch_size, c.lr, c.steps_per_generation, c.lengths)
    assert nov.optimizer.param_groups[0]["lr"] == c.lr
    seeded = SeqAENovelty(L * D, SAMPLES, seed=0)
    np.testing.assert_array_equal(nov.score(path()), seeded.score(path()))


def test_real_points_read_float_lengths_as_steps_and_stop_at_l():
    """Lengths read back from a table come as floats; an episode longer than the horizon has L points."""
    nov = SeqAENovelty(L * D, SAMPLES, hidden=4)
    assert list(nov.real_points(4, np.array([40.0, 40.5, 41.0, 1e6]))) == list(nov.real_points(4, np.array([40, 40, 41, 10**6])))
    assert list(nov.real_points(2, np.array([40, 10**6]))) == [4, L]
