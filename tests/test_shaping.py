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
