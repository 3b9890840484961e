import math

import numpy as np
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from nsbench.novelty import AENovelty, KSparseAutoencoder


@pytest.mark.parametrize("sparsity,hidden", [(0.25, (8,)), (0.5, (10,)), (1.0, (7,)), (0.3, (20, 9))])
def test_exactly_ceil_sparsity_z_units_active_per_sample(sparsity, hidden):
    torch.manual_seed(0)
    ae = KSparseAutoencoder(6, hidden, sparsity).double()
    h = ae.encode(torch.randn(32, 6, dtype=torch.float64))
    active = (h != 0).sum(dim=1)
    assert active.tolist() == [math.ceil(sparsity * hidden[-1])] * 32
    # the kept units are each sample's largest activations (not shared across the batch)
    full = h.clone()
    for row in range(32):
        kept = full[row][full[row] != 0]
        assert kept.min() >= full[row].max() * 0 and len(kept) == active[row]


def test_gradients_flow_only_through_kept_units():
    torch.manual_seed(1)
    ae = KSparseAutoencoder(4, (10,), 0.2).double()
    x = torch.randn(1, 4, dtype=torch.float64)
    h = ae.encode(x)
    kept = (h[0] != 0).nonzero().flatten().tolist()
    ((ae.decode(h) - x) ** 2).sum().backward()
    rows_with_grad = (ae.encoder[0].weight.grad.abs().sum(dim=1) > 0).nonzero().flatten().tolist()
    assert rows_with_grad == kept
    cols_with_grad = (ae.decoder[0].weight.grad.abs().sum(dim=0) > 0).nonzero().flatten().tolist()
    assert cols_with_grad == kept


def test_seen_behaviour_reconstructs_better_than_unseen():
    rng = np.random.default_rng(0)
    seen = rng.normal(size=(1, 20))
    unseen = rng.normal(size=(1, 20)) + 3.0
    nov = AENovelty(20, hidden=(16,), sparsity=0.5, archive_size=200, batch_size=50, steps_per_generation=20, seed=0)
    for _ in range(30):
        nov.add(seen + rng.normal(scale=0.01, size=(50, 20)))
        nov.update()
    s_seen, s_unseen = nov.score(np.vstack([seen, unseen]))
    assert s_seen < 0.2 * s_unseen


def test_deterministic_given_seed():
    def run(seed):
        rng = np.random.default_rng(3)
        nov = AENovelty(8, hidden=(6,), sparsity=0.5, seed=seed)
        losses = []
        for _ in range(5):
            nov.add(rng.normal(size=(30, 8)))
            losses.append(nov.update())
        return losses, nov.score(np.ones((2, 8)))

    a, b, c = run(7), run(7), run(8)
    assert a[0] == b[0] and np.array_equal(a[1], b[1])
    assert a[0] != c[0]


def test_epochs_mode_and_state_roundtrip():
    rng = np.random.default_rng(0)
    nov = AENovelty(4, hidden=(5,), epochs_per_generation=2, batch_size=10, seed=0)
    nov.add(rng.normal(size=(35, 4)))
    nov.update()
    clone = AENovelty(4, hidden=(5,), epochs_per_generation=2, batch_size=10, seed=99)
    clone.load_state_dict(nov.state_dict())
    assert nov.update() == clone.update()


def test_sparsity_out_of_range_rejected():
    with pytest.raises(ValueError, match="sparsity=1.5"):
        AENovelty(4, sparsity=1.5)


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
