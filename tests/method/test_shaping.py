import numpy as np

from nsbench.method.shaping import centred_ranks, combine_ranks


def test_centred_ranks():
    np.testing.assert_allclose(centred_ranks([3.0, 1.0, 2.0]), [0.5, -0.5, 0.0])
    assert centred_ranks([1.0, 1.0, 1.0]).tolist() == [0.0, 0.0, 0.0]  # ties: no preference
    assert centred_ranks([-np.inf, 0.0, 1.0])[0] == -0.5
    assert centred_ranks([2.0, 1.0]).tolist() == [0.5, -0.5]  # two members already rank
    for few in ([], [7.0]):  # fewer than two: nothing to prefer, in the input's shape
        got = centred_ranks(few)
        assert got.shape == (len(few),) and got.dtype == np.float64 and not got.any()


def test_combine_ranks_weights_reward_and_novelty_ranks():
    returns, novelty = np.array([1.0, 2.0, 3.0]), np.array([3.0, 2.0, 1.0])
    np.testing.assert_allclose(combine_ranks(returns, novelty, 1.0)[0], [-0.5, 0.0, 0.5])
    np.testing.assert_allclose(combine_ranks(returns, novelty, 0.0)[0], [0.5, 0.0, -0.5])
    np.testing.assert_allclose(combine_ranks(returns, novelty, 0.25)[0], [0.25, 0.0, -0.25])
    # integer inputs (e.g. a task's step counts) are ranked the same, not refused
    np.testing.assert_allclose(combine_ranks([1, 2, 3], [3, 2, 1], 0.25)[0], [0.25, 0.0, -0.25])


def test_a_nonfinite_member_gets_the_worst_rank_in_both_and_inputs_are_kept():
    returns, novelty = np.array([1.0, np.nan, 3.0, 2.0]), np.array([0.0, 5.0, np.inf, 1.0])
    scores, bad = combine_ranks(returns, novelty, 0.5)
    assert bad.tolist() == [False, True, True, False]
    assert scores[1] == scores[2] == scores.min()
    assert np.isnan(returns[1]) and np.isinf(novelty[2])  # the caller's arrays are not overwritten


def test_authors_ranks_give_ties_the_rank_of_their_last_occurrence():
    """core_components/estimators.py ES._fit_rank_scaler at 612a1c7: argsort ranks, then a dict
    from value to centred rank, in float32."""
    from nsbench.core.records import mirrored_order
    from nsbench.method.shaping import authors_centred_ranks

    np.testing.assert_allclose(authors_centred_ranks(np.array([1.0, 1.0, 2.0])), [0.0, 0.0, 0.5])
    # (3, 1, 3, 2): argsort ranks (2, 0, 3, 1) -> centred (1/6, -1/2, 1/2, -1/6); the two 3s both
    # take 1/2 (the dict's last write), computed in float32 as theirs was
    got = authors_centred_ranks(np.array([3.0, 1.0, 3.0, 2.0]))
    want = np.array([3, 0, 3, 1], dtype=np.float32) / np.float32(3) - np.float32(0.5)
    assert got.tolist() == want.astype(np.float64).tolist() and got.dtype == np.float64
    # their member order (+eps members first) gives every member the same rank: under a stable
    # sort a tie's last occurrence holds its highest rank in any order
    x = np.array([3.0, 1.0, 3.0, 2.0, 1.0, 3.0])
    order = mirrored_order(6)
    assert order.tolist() == [0, 2, 4, 1, 3, 5]
    in_their_order = np.empty(6)
    in_their_order[order] = authors_centred_ranks(x[order])
    assert in_their_order.tolist() == authors_centred_ranks(x).tolist()
    assert authors_centred_ranks([2, 1]).tolist() == [0.5, -0.5]  # two members; integers too
    x = np.random.default_rng(0).normal(size=8)  # no ties: the same as average ranks
    np.testing.assert_allclose(authors_centred_ranks(x), centred_ranks(x), atol=1e-6)


def test_average_ranks_are_scipys_rankdata_exactly():
    """centred_ranks ranks without scipy (its import is 0.9 s of every run's start-up): the ranks
    must be scipy's, bit for bit, on ties, infinities and NaN."""
    from scipy.stats import rankdata

    from nsbench.method.shaping import average_ranks

    rng = np.random.default_rng(0)
    for i in range(500):
        n = int(rng.integers(1, 40))
        x = rng.integers(0, int(rng.integers(1, 8)), n).astype(float)
        x[rng.integers(0, n)] = [-np.inf, np.inf, np.nan, 0.5][i % 4]
        ours, theirs = average_ranks(x), rankdata(x)
        assert ours.dtype == theirs.dtype and np.array_equal(ours, theirs, equal_nan=True), x
