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
    # the kept units are each sample's largest activations of the unmasked code (not shared across the batch)
    x = torch.randn(32, 6, dtype=torch.float64)
    unmasked = x
    for layer in ae.encoder:
        unmasked = torch.sigmoid(layer(unmasked))
    h = ae.encode(x)
    k = math.ceil(sparsity * hidden[-1])
    for row in range(32):
        kept = set((h[row] != 0).nonzero().flatten().tolist())
        assert kept == set(torch.topk(unmasked[row], k).indices.tolist())
        assert torch.equal(h[row][sorted(kept)], unmasked[row][sorted(kept)])


def test_topk_keeps_a_hand_made_rows_largest_units():
    from nsbench.novelty.autoencoder import sparse_code

    code = torch.tensor([[0.1, 0.9, 0.5, 0.3], [0.8, 0.2, 0.7, 0.9]], dtype=torch.float64)
    assert sparse_code(code, 2, "topk").tolist() == [[0.0, 0.9, 0.5, 0.0], [0.8, 0.0, 0.0, 0.9]]
    # the authors' mask keeps the smallest (their defect), per row or as the batch's union
    assert sparse_code(code, 1, "authors").tolist() == [[0.1, 0.0, 0.0, 0.0], [0.0, 0.2, 0.0, 0.0]]
    assert sparse_code(code, 1, "authors", batch_union=True).tolist() == [[0.1, 0.9, 0.0, 0.0], [0.8, 0.2, 0.0, 0.0]]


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


def test_authors_mask_keeps_the_smallest_units_and_on_a_batch_their_union():
    """novelty_components/AENovelty.py AE.forward at 612a1c7: argsort ascending, k =
    int(Z * sparsity), masks[:, top_indices] = 1 (every row's indices, for every row)."""
    ae = KSparseAutoencoder(4, (4,), sparsity=0.6, mask="authors")
    assert ae.active == 2  # floor(2.4); the paper's k-sparse keeps ceil: 3
    with torch.no_grad():
        ae.encoder[0].weight.copy_(torch.eye(4) * 10)
        ae.encoder[0].bias.zero_()
    x = torch.tensor([[0.1, 0.9, 0.2, 0.8], [0.7, 0.3, 0.6, 0.4]])
    codes = torch.sigmoid(10 * x)
    alone = ae.encode(x)  # scoring: one behaviour at a time, so each row its own two smallest
    assert (alone[0] != 0).tolist() == [True, False, True, False] and (alone[1] != 0).tolist() == [False, True, False, True]
    batch = ae.encode(x, batch_union=True)  # training on a batch: the union {0, 2} | {1, 3}: nothing zeroed
    torch.testing.assert_close(batch, codes)


def test_first_archive_freezes_once_full():
    """AENovelty.py AutoEncoderBasedDetection._add_behaviors at 612a1c7: behaviors[:archive_size]."""
    from nsbench.novelty.archive import FirstArchive

    a = FirstArchive(3, 1)
    a.add(np.array([[1.0], [2.0]]))
    a.add(np.array([[3.0], [4.0], [5.0]]))
    assert a.ordered().ravel().tolist() == [1.0, 2.0, 3.0] and len(a) == 3


def test_mse_scores_are_the_mean_error_and_fixed_passes_ignore_the_generator():
    """AENovelty.py AE.train at 612a1c7: passes in stored order, a fresh Adam per pass, MSELoss."""
    rows = np.random.default_rng(0).normal(size=(6, 4))

    def make(**kw):
        ae = AENovelty(4, hidden=(3,), seed=1, batch_size=2, epochs_per_generation=2, **kw)
        ae.add(rows)
        return ae

    sse, mse = make(), make(loss="mse")
    np.testing.assert_allclose(mse.score(rows), sse.score(rows) / 4)
    a, b = make(batch_order="fixed", reset_per_pass=True), make(batch_order="fixed", reset_per_pass=True)
    b.generator.manual_seed(999)  # a shuffled pass would now differ
    assert a.update() == b.update()
    steps = [s["step"] for s in a.optimizer.state.values()]
    assert all(int(s) == 3 for s in steps)  # a fresh Adam for the second pass: 6 rows / 2 per batch
    c, d = make(), make()
    d.generator.manual_seed(999)
    assert c.update() != d.update()


def test_the_authors_archive_order_on_a_hand_made_generation():
    """archive_order=mirrored adds a generation as estimators.py _parse_obj_values (612a1c7) does:
    every +eps member, every -eps member, then (es_trainer.py run_epoch) the centre; with the
    authors' first-policy buffer that decides which members a full buffer keeps."""
    gen = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0], [9.0, 9.0]])  # +e0, -e0, +e1, -e1, centre
    mirrored = AENovelty(2, hidden=(2,), archive_size=10, archive_order="mirrored")
    mirrored.add(gen)
    assert mirrored.archive_data()[:, 0].tolist() == [0.0, 2.0, 1.0, 3.0, 9.0]
    first = AENovelty(2, hidden=(2,), archive_size=3, archive_order="mirrored", archive_policy="first")
    first.add(gen[:4], centre=False)
    first.add(gen[4:], centre=True)
    assert first.archive_data()[:, 0].tolist() == [0.0, 2.0, 1.0]
    interleaved = AENovelty(2, hidden=(2,), archive_size=10)
    interleaved.add(gen)
    assert interleaved.archive_data()[:, 0].tolist() == [0.0, 1.0, 2.0, 3.0, 9.0]


def test_calling_the_model_reconstructs_through_its_sparse_code():
    torch.manual_seed(1)
    ae = KSparseAutoencoder(6, (10,), 0.5, mask="authors").double()
    x = torch.randn(4, 6, dtype=torch.float64)
    assert torch.equal(ae(x), ae.decode(ae.encode(x)))
    assert torch.equal(ae(x, batch_union=True), ae.decode(ae.encode(x, batch_union=True)))
    assert not torch.equal(ae(x, batch_union=True), ae(x))  # the union keeps more units


def test_a_checkpoint_that_named_the_archive_buffer_still_loads():
    """Checkpoints of earlier releases called the AE's archive "buffer"."""
    ae = AENovelty(4, hidden=(6,), sparsity=0.5, archive_size=10, batch_size=4, seed=0)
    rows = np.random.default_rng(0).normal(size=(7, 4))
    ae.add(rows)
    state = ae.state_dict()
    old = {("buffer" if k == "archive" else k): v for k, v in state.items()}
    again = AENovelty(4, hidden=(6,), sparsity=0.5, archive_size=10, batch_size=4, seed=0)
    again.load_state_dict(old)
    np.testing.assert_array_equal(again.archive.ordered(), ae.archive.ordered())
    np.testing.assert_array_equal(again.score(rows), ae.score(rows))


def test_a_saved_state_does_not_move_when_the_model_trains_on():
    ae = AENovelty(4, hidden=(6,), sparsity=0.5, archive_size=20, batch_size=4, seed=0)
    ae.add(np.random.default_rng(0).normal(size=(9, 4)))
    state = ae.state_dict()
    frozen = {k: v.clone() for k, v in state["model"].items()}
    ae.update()
    assert all(torch.equal(state["model"][k], frozen[k]) for k in frozen)  # a checkpoint, not a view
    assert not all(torch.equal(ae.model.state_dict()[k], frozen[k]) for k in frozen)
