"""Property-based tests (hypothesis) of the novelty scorers and the BC extraction."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from nsbench.envs.behaviors import BC_FUNCTIONS, sample_steps
from nsbench.novelty import AENovelty, KNNNovelty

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


@settings(max_examples=15, deadline=None)
@given(st.integers(2, 10), st.integers(1, 30), st.floats(0.05, 1.0), st.data())
def test_ae_scores_shapes_finite_nonnegative(dim, n, sparsity, data):
    rows = data.draw(arrays(np.float64, (n, dim), elements=st.floats(-10, 10)))
    ae = AENovelty(dim, hidden=(8,), sparsity=sparsity, seed=0, steps_per_generation=2, batch_size=8)
    ae.add(rows)
    loss = ae.update()
    s = ae.score(rows)
    assert s.shape == (n,) and np.isfinite(s).all() and (s >= 0).all() and np.isfinite(loss)
    np.testing.assert_allclose(ae.score(rows[::-1]), s[::-1])  # per-sample: order of the batch is irrelevant


@settings(max_examples=50, deadline=None)
@given(st.integers(2, 2000), st.data())
def test_sample_steps_exactly_l_increasing_ending_at_horizon(horizon, data):
    length = data.draw(st.integers(2, horizon))
    s = sample_steps(horizon, length)
    assert len(s) == length and s[-1] == horizon and s[0] >= 1 and np.all(np.diff(s) > 0)


@settings(max_examples=50, deadline=None)
@given(arrays(np.float64, (5, 4), elements=finite), arrays(np.float64, (5, 4), elements=finite))
def test_forward_offset_never_negative_in_x(start_q, q):
    bc = BC_FUNCTIONS["forward_offset_xz"]
    out = bc.fn(q, bc.start(start_q))
    assert out.shape == (5, 2) and (out[:, 0] >= 0).all()
    np.testing.assert_allclose(out[:, 1], q[:, 1] - start_q[:, 1])
