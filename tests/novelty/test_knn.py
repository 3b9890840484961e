import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from nsbench.novelty import KNNNovelty


def brute_force(queries, archive, k, squared):
    out = []
    for q in queries:
        d = np.array([np.sum((q - a) ** 2) for a in archive])
        d = d if squared else np.sqrt(d)
        out.append(np.sort(d)[: min(k, len(archive))].mean())
    return np.array(out)


@pytest.mark.parametrize("metric", ["euclidean", "sqeuclidean"])
@pytest.mark.parametrize("chunk_rows", [7, 65536])
def test_matches_brute_force(metric, chunk_rows):
    rng = np.random.default_rng(0)
    knn = KNNNovelty(dim=5, k=10, archive_size=100, metric=metric, chunk_rows=chunk_rows)
    archive = rng.normal(size=(60, 5))
    knn.add(archive)
    q = rng.normal(size=(13, 5))
    np.testing.assert_allclose(knn.score(q), brute_force(q, archive, 10, metric == "sqeuclidean"), rtol=1e-9, atol=1e-9)


def test_fifo_eviction_keeps_most_recent():
    knn = KNNNovelty(dim=1, k=1, archive_size=3)
    knn.add(np.array([[0.0], [1.0]]))
    knn.add(np.array([[2.0], [3.0], [4.0]]))
    assert sorted(knn.archive.data[:, 0]) == [2.0, 3.0, 4.0]
    assert knn.archive.ordered()[:, 0].tolist() == [2.0, 3.0, 4.0]
    # 0 was evicted: a query at 0 is now 2 away from its nearest neighbour
    assert knn.score(np.array([[0.0]]))[0] == pytest.approx(2.0)


def test_empty_archive_scores_zero_and_few_entries_average_all():
    knn = KNNNovelty(dim=2, k=10, archive_size=50)
    assert knn.score(np.ones((4, 2))).tolist() == [0.0] * 4
    knn.add(np.array([[0.0, 0.0], [3.0, 4.0]]))
    assert knn.score(np.array([[0.0, 0.0]]))[0] == pytest.approx(2.5)  # mean of 0 and 5


def test_archive_smaller_than_k_is_rejected():
    with pytest.raises(ValueError, match="archive_size=5"):
        KNNNovelty(dim=2, k=10, archive_size=5)


finite = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 6), st.integers(1, 40), st.integers(1, 8), st.integers(1, 12), st.data())
def test_knn_shapes_finite_nonnegative_and_archive_order_free(dim, n_archive, n_query, k, data):
    archive = data.draw(arrays(np.float64, (n_archive, dim), elements=finite))
    queries = data.draw(arrays(np.float64, (n_query, dim), elements=finite))
    knn = KNNNovelty(dim, k=k, archive_size=max(k, n_archive))
    knn.add(archive)
    s = knn.score(queries)
    assert s.shape == (n_query,) and np.isfinite(s).all() and (s >= 0).all()
    perm = np.random.default_rng(0).permutation(n_archive)
    other = KNNNovelty(dim, k=k, archive_size=max(k, n_archive))
    other.add(archive[perm])
    np.testing.assert_allclose(other.score(queries), s, rtol=1e-9, atol=1e-6)
    # a query that is itself archived, with k = 1, has novelty ~0
    if k == 1:
        assert knn.score(archive[:1])[0] <= 1e-6 * (1 + np.abs(archive[0]).max())


def test_authors_sequential_scoring_and_zero_until_more_than_k():
    """novelty_components/KNNNovelty.py NearestNeighborDetection.get_novelty/save_behaviors and
    core_components/estimators.py ES._parse_obj_values at 612a1c7: members scored one at a time,
    +eps members first, each saved before the next; novelty 0 while fitted_count <= k."""
    knn = KNNNovelty(1, k=1, archive_size=3, sequential=True, zero_until_k=True)
    knn.add(np.array([[0.0]]))  # one archived (as if a lone centre): seen = 1
    # members in nsbench's order (+0, -0, +1, -1) = (1, 5, 2, 10); theirs: 1, 2, 5, 10
    # 1: seen 1 <= k -> 0; 2: nearest of {0, 1} -> 1; 5: of {0, 1, 2} -> 3; 10: of {1, 2, 5} (FIFO 3) -> 5
    np.testing.assert_allclose(knn.score(np.array([[1.0], [5.0], [2.0], [10.0]])), [0.0, 3.0, 1.0, 5.0])
    knn.add(np.array([[1.0], [5.0], [2.0], [10.0], [7.0]]))  # then the centre (last row)
    assert knn.archive.ordered().ravel().tolist() == [5.0, 10.0, 7.0] and knn.seen == 6


def test_zero_until_k_counts_every_behaviour_ever_archived():
    knn = KNNNovelty(1, k=2, archive_size=2, zero_until_k=True)
    knn.add(np.array([[0.0], [1.0]]))
    assert knn.score(np.array([[3.0]])).tolist() == [0.0]  # 2 seen, not more than k
    knn.add(np.array([[2.0]]))
    assert knn.score(np.array([[3.0]])).tolist() == [1.5]  # mean of the distances to 2 and 1


def test_the_authors_order_when_the_centre_comes_after_the_update():
    """es.centre_eval=after_update (es_trainer.py run_epoch at 612a1c7): the members go in first,
    +eps block then -eps block (add(..., centre=False)), and the updated centre alone afterwards."""
    knn = KNNNovelty(1, k=1, archive_size=10, sequential=True)
    knn.add(np.array([[1.0], [5.0], [2.0], [10.0]]), centre=False)  # +0, -0, +1, -1
    knn.add(np.array([[7.0]]), centre=True)
    assert knn.archive.ordered().ravel().tolist() == [1.0, 2.0, 5.0, 10.0, 7.0] and knn.seen == 5


def test_sequential_scoring_counts_each_member_archived_before_the_next():
    """k = 3 from an empty archive: the first four members scored (+eps first) see at most 3
    behaviours ever archived and score 0; the fifth and sixth see 4 and 5 and score."""
    knn = KNNNovelty(1, k=3, archive_size=10, sequential=True, zero_until_k=True)
    q = np.array([[0.0], [10.0], [1.0], [20.0], [3.0], [40.0]])  # order scored: 0, 1, 3, 10, 20, 40
    got = knn.score(q)
    assert got[[0, 2, 4, 1]].tolist() == [0.0, 0.0, 0.0, 0.0]
    assert got[3] == pytest.approx(np.mean([20 - 10, 20 - 3, 20 - 1]))   # 20 against {0, 1, 3, 10}
    assert got[5] == pytest.approx(np.mean([40 - 20, 40 - 10, 40 - 3]))   # 40 against {0, 1, 3, 10, 20}
    assert knn.seen == 0  # scoring archives nothing: add() does


def test_a_checkpoint_written_before_the_count_existed_counts_its_archive():
    knn = KNNNovelty(1, k=1, archive_size=5)
    knn.add(np.array([[0.0], [1.0], [2.0]]))
    state = knn.state_dict()
    assert state["seen"] == 3
    old = {k: v for k, v in state.items() if k != "seen"}
    again = KNNNovelty(1, k=1, archive_size=5)
    again.load_state_dict(old)
    assert again.seen == 3 and again.archive.ordered().ravel().tolist() == [0.0, 1.0, 2.0]


def test_float32_behaviours_score_as_their_float64_values():
    rng = np.random.default_rng(3)
    archive, q = rng.normal(size=(40, 6)) * 1000, rng.normal(size=(5, 6)).astype(np.float32) * 1000
    knn = KNNNovelty(6, k=4, archive_size=50)
    knn.add(archive)
    np.testing.assert_allclose(knn.score(q), brute_force(q.astype(np.float64), archive, 4, False), rtol=1e-12)


def test_a_behaviour_already_archived_is_at_distance_zero_never_nan():
    """|q|^2 + |a|^2 - 2 q.a rounds below 0 for about one vector in five: clipped to 0, not
    sqrt'ed into NaN (and rounding up leaves a distance far below the vector's own size)."""
    rng = np.random.default_rng(1)
    points = rng.normal(size=(200, 7)) * rng.uniform(0.1, 100, size=(200, 1))
    for x in points:
        knn = KNNNovelty(7, k=1, archive_size=1)
        knn.add(x[None])
        got = knn.score(x[None])[0]
        assert 0.0 <= got <= 1e-6 * np.linalg.norm(x)


def test_the_defaults_are_the_papers_and_bad_options_are_named():
    knn = KNNNovelty(3)
    assert (knn.k, knn.archive.capacity, knn.metric, knn.sequential, knn.zero_until_k) == (10, 1000, "euclidean",
                                                                                          False, False)
    with pytest.raises(ValueError, match=r"^metric='cosine': allowed are euclidean, sqeuclidean$"):
        KNNNovelty(3, metric="cosine")
    with pytest.raises(ValueError, match=r"^k=0: must be >= 1$"):
        KNNNovelty(3, k=0)


def test_sequential_archiving_puts_plus_eps_members_first_then_the_rest_in_two_dimensions():
    knn = KNNNovelty(2, k=1, archive_size=10, sequential=True)
    rows = np.arange(10.0).reshape(5, 2)  # members (+0, -0, +1, -1) then the centre
    knn.add(rows)
    assert knn.archive.ordered().tolist() == rows[[0, 2, 1, 3, 4]].tolist()
    after = KNNNovelty(2, k=1, archive_size=10, sequential=True)
    after.add(rows[:4], centre=False)  # the centre comes after the update: members only
    assert after.archive.ordered().tolist() == rows[[0, 2, 1, 3]].tolist() and after.seen == 4


def test_many_queries_score_the_mean_of_exactly_their_k_nearest():
    """A thousand queries against a full archive, vectorised against one at a time: partition's
    kth must be k - 1. With k - 2, numpy's selection leaves the kth's neighbour beside it in most
    rows or in all, by CPU (an AVX-512 one got all 1,000 right at k = 10); at k = 1 it would take
    any element (kth -1 only moves the largest to the end), on every CPU."""
    rng = np.random.default_rng(1)
    archive, q = rng.normal(size=(1000, 73)), rng.normal(size=(1000, 73))
    knn = KNNNovelty(dim=73, k=10, archive_size=1000, metric="sqeuclidean")
    knn.add(archive)
    want = np.array([np.sort(((archive - row) ** 2).sum(axis=1))[:10].mean() for row in q])
    np.testing.assert_allclose(knn.score(q), want, rtol=1e-9)
    nearest = KNNNovelty(dim=73, k=1, archive_size=1000, metric="sqeuclidean")
    nearest.add(archive)
    np.testing.assert_allclose(nearest.score(q), [((archive - row) ** 2).sum(axis=1).min() for row in q], rtol=1e-9)


def test_an_unpaired_last_member_stays_in_the_plus_block_without_the_centre():
    """An odd population (es.mirrored=false) under the authors' order: +eps members 0, 2, 4, then 1, 3."""
    knn = KNNNovelty(1, k=1, archive_size=10, sequential=True)
    knn.add(np.array([[0.0], [1.0], [2.0], [3.0], [4.0]]), centre=False)
    assert knn.archive.ordered().ravel().tolist() == [0.0, 2.0, 4.0, 1.0, 3.0]
