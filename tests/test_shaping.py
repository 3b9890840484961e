import numpy as np

from nsbench.shaping import centred_ranks, combine_ranks


def test_centred_ranks():
    np.testing.assert_allclose(centred_ranks([3.0, 1.0, 2.0]), [0.5, -0.5, 0.0])
    assert centred_ranks([1.0, 1.0, 1.0]).tolist() == [0.0, 0.0, 0.0]  # ties: no preference
    assert centred_ranks([-np.inf, 0.0, 1.0])[0] == -0.5


def test_combine_ranks_weights_reward_and_novelty_ranks():
    returns, novelty = np.array([1.0, 2.0, 3.0]), np.array([3.0, 2.0, 1.0])
    np.testing.assert_allclose(combine_ranks(returns, novelty, 1.0)[0], [-0.5, 0.0, 0.5])
    np.testing.assert_allclose(combine_ranks(returns, novelty, 0.0)[0], [0.5, 0.0, -0.5])
    np.testing.assert_allclose(combine_ranks(returns, novelty, 0.25)[0], [0.25, 0.0, -0.25])


def test_a_nonfinite_member_gets_the_worst_rank_in_both_and_inputs_are_kept():
    returns, novelty = np.array([1.0, np.nan, 3.0, 2.0]), np.array([0.0, 5.0, np.inf, 1.0])
    scores, bad = combine_ranks(returns, novelty, 0.5)
    assert bad.tolist() == [False, True, True, False]
    assert scores[1] == scores[2] == scores.min()
    assert np.isnan(returns[1]) and np.isinf(novelty[2])  # the caller's arrays are not overwritten


def test_authors_ranks_give_ties_the_rank_of_their_last_occurrence():
    """core_components/estimators.py ES._fit_rank_scaler at 612a1c7: argsort ranks in their
    member order (+eps members first), then a dict from value to centred rank."""
    from nsbench.shaping import authors_centred_ranks, mirrored_order

    np.testing.assert_allclose(authors_centred_ranks(np.array([1.0, 1.0, 2.0])), [0.0, 0.0, 0.5])
    # members (+eps0, -eps0, +eps1, -eps1) = (3, 1, 3, 2): their order is (3, 3, 1, 2), argsort ranks
    # (2, 3, 0, 1) -> centred (1/6, 1/2, -1/2, -1/6); the two 3s both take 1/2 (the dict's last write)
    got = authors_centred_ranks(np.array([3.0, 1.0, 3.0, 2.0]), mirrored_order(4))
    np.testing.assert_allclose(got, [0.5, -0.5, 0.5, -1 / 6], rtol=1e-6)
    assert mirrored_order(6).tolist() == [0, 2, 4, 1, 3, 5]
    x = np.random.default_rng(0).normal(size=8)  # no ties: the same as average ranks
    np.testing.assert_allclose(authors_centred_ranks(x, mirrored_order(8)), centred_ranks(x), atol=1e-6)
