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


def test_the_defaults_are_the_configs_and_train_as_they_do():
    """AENovelty(dim) is the novelty=ae config's defaults (seed 0): every option, and the numbers."""
    import dataclasses

    from nsbench.config.novelty import AENovelty as Config
    from nsbench.novelty.archive import FIFOArchive

    c = {f.name: f.default for f in dataclasses.fields(Config) if f.name not in ("kind", "buffer")}
    c["hidden"] = tuple(Config().hidden)
    plain, explicit = AENovelty(12), AENovelty(12, **c, seed=0)
    assert type(plain.archive) is FIFOArchive and plain.archive.capacity == c["archive_size"]
    assert [layer.out_features for layer in plain.model.encoder] == list(c["hidden"])
    assert plain.model.active == math.ceil(c["sparsity"] * c["hidden"][-1]) and plain.model.mask == c["mask"]
    assert (plain.batch_size, plain.lr, plain.steps_per_generation, plain.epochs_per_generation) == (
        c["batch_size"], c["lr"], c["steps_per_generation"], c["epochs_per_generation"])
    assert (plain.reset_optimizer, plain.reset_per_pass, plain.batch_order, plain.loss, plain.archive_order) == (
        c["reset_optimizer"], c["reset_per_pass"], c["batch_order"], c["loss"], c["archive_order"])
    assert plain.optimizer.param_groups[0]["lr"] == c["lr"]
    rows = np.random.default_rng(0).normal(size=(51, 12))
    for scorer in (plain, explicit):
        scorer.add(rows)
        scorer.update()
    np.testing.assert_array_equal(plain.score(rows), explicit.score(rows))


def _error_by_hand(model, x, options, mask_union):
    """The AE's per-sample error with the weights read off the model and the rest from the
    options: sigmoid encoder layers, the k-sparse code (topk: the ceil(s Z) largest units; authors:
    the floor(s Z) smallest, their union over a training batch), sigmoid decoder layers but a
    linear last one, the squared error summed (sse) or averaged (mse) over the BC."""
    h = x
    for layer in model.encoder:
        h = torch.sigmoid(h @ layer.weight.T + layer.bias)
    z, s = options["hidden"][-1], options["sparsity"]
    if options.get("mask") == "authors":
        keep = torch.zeros_like(h).scatter_(-1, torch.argsort(h, dim=-1)[:, :int(z * s)], 1.0)
        h = h * (keep.amax(dim=0, keepdim=True) if mask_union else keep)
    else:
        h = h * torch.zeros_like(h).scatter_(-1, torch.topk(h, math.ceil(z * s), dim=-1).indices, 1.0)
    for i, layer in enumerate(model.decoder):
        h = h @ layer.weight.T + layer.bias
        h = torch.sigmoid(h) if i < len(model.decoder) - 1 else h
    err = ((h - x) ** 2).sum(dim=-1)
    return err / x.shape[-1] if options.get("loss") == "mse" else err


AE_TRAINING = {
    "paper": dict(hidden=(6, 4), sparsity=0.5, archive_size=30, batch_size=8),
    "fresh Adam": dict(hidden=(6, 4), sparsity=0.5, archive_size=30, batch_size=8, reset_optimizer=True),
    "authors": dict(hidden=(6,), sparsity=0.5, archive_size=12, batch_size=5, mask="authors", loss="mse",
                    archive_policy="first", batch_order="fixed", epochs_per_generation=2, reset_per_pass=True),
    "epochs": dict(hidden=(6,), sparsity=0.5, archive_size=12, batch_size=5, epochs_per_generation=2),
    "fixed order, wrapped": dict(hidden=(6,), sparsity=0.5, archive_size=12, batch_size=5, batch_order="fixed",
                                 epochs_per_generation=1),
}


@pytest.mark.parametrize("name", AE_TRAINING)
def test_training_is_a_plain_torch_loop_over_the_archive(name):
    """update() against torch.optim.Adam driven by hand over the same minibatches: the scores, the
    losses and the weights after three generations (one Adam kept across generations unless the
    options say fresh ones), so the machinery that stacks models for a fleet changes nothing."""
    import copy

    options = AE_TRAINING[name]
    nov = AENovelty(5, lr=0.03, seed=2, **options)
    ref = copy.deepcopy(nov)  # the same weights, archive and minibatch generator
    adam = torch.optim.Adam(ref.model.parameters(), lr=0.03)
    rng = np.random.default_rng(4)
    for g in range(3):
        rows = rng.normal(size=(7, 5))
        nov.add(rows)
        ref.add(rows)
        loss = nov.update()
        if options.get("reset_optimizer"):
            adam = torch.optim.Adam(ref.model.parameters(), lr=0.03)
        data = torch.as_tensor(ref.archive.ordered() if options.get("batch_order") == "fixed" else ref.archive.data)
        for batches in ref._passes(len(ref.archive)):
            if options.get("reset_per_pass"):
                adam = torch.optim.Adam(ref.model.parameters(), lr=0.03)
            for idx in batches:
                want = _error_by_hand(ref.model, data[idx], options, True).mean()
                adam.zero_grad()
                want.backward()
                adam.step()
        assert loss == pytest.approx(float(want), rel=1e-12, abs=1e-15)
        for p, q in zip(nov.model.parameters(), ref.model.parameters()):
            torch.testing.assert_close(p, q, rtol=1e-12, atol=1e-14)
        with torch.no_grad():
            want_scores = _error_by_hand(ref.model, torch.as_tensor(rows), options, False).numpy()
        np.testing.assert_allclose(nov.score(rows), want_scores, rtol=1e-12)


def test_a_stacked_code_keeps_each_rows_largest_units_whatever_the_batch_size():
    """(R, b, Z) codes of R stacked models, with fewer rows than kept units: each row as alone."""
    from nsbench.novelty.autoencoder import sparse_code

    h = torch.rand(3, 2, 16, generator=torch.Generator().manual_seed(0), dtype=torch.float64)
    stacked = sparse_code(h, 5, "topk")
    for r in range(3):
        torch.testing.assert_close(stacked[r], sparse_code(h[r], 5, "topk"), rtol=0, atol=0)
        assert (stacked[r] != 0).sum(dim=-1).tolist() == [5, 5]


@pytest.mark.parametrize("kw, message", [({"sparsity": 0.0}, "sparsity=0.0: must be in (0, 1]"),
                                         ({"sparsity": 0.25, "mask": "largest"}, "mask='largest': allowed are topk, authors")])
def test_a_bad_code_option_is_named_with_what_is_allowed(kw, message):
    with pytest.raises(ValueError) as e:
        KSparseAutoencoder(4, (8,), **kw)
    assert str(e.value) == message


@pytest.mark.parametrize("kw, message", [
    ({"hidden": ()}, "hidden=[]: needs at least one layer of >= 1 unit"),
    ({"hidden": (4, 0)}, "hidden=[4, 0]: needs at least one layer of >= 1 unit"),
    ({"archive_order": "random"}, "archive_order='random': allowed are interleaved, mirrored"),
    ({"archive_policy": "newest"}, "archive_policy='newest': allowed are fifo, first"),
    ({"batch_order": "sorted"}, "batch_order='sorted': allowed are random, fixed"),
    ({"loss": "l1"}, "loss='l1': allowed are sse, mse"),
    ({"steps_per_generation": 0}, "steps_per_generation=0, epochs_per_generation=None: each must be an integer >= 1 "
                                  "(epochs may be None)"),
    ({"epochs_per_generation": 0}, "steps_per_generation=5, epochs_per_generation=0: each must be an integer >= 1 "
                                   "(epochs may be None)"),
    ({"batch_order": "fixed"}, "batch_order='fixed' needs epochs_per_generation (passes in stored order)"),
])
def test_a_bad_ae_option_is_one_line_naming_it(kw, message):
    with pytest.raises(ValueError) as e:
        AENovelty(4, **kw)
    assert str(e.value) == message


def test_a_one_unit_code_and_one_step_a_generation_are_allowed():
    assert AENovelty(4, hidden=(1,)).model.code_size == 1
    assert AENovelty(4, steps_per_generation=1, epochs_per_generation=1).steps_per_generation == 1


@pytest.mark.parametrize("centre", [True, False])
def test_the_authors_archive_order_is_the_plus_block_then_the_minus_block_then_the_centre(centre):
    """estimators.py _parse_obj_values at 612a1c7: every +eps member, every -eps member, the centre;
    nsbench's generation interleaves +eps_j, -eps_j."""
    generation = np.arange(14.0).reshape(7, 2)[: 7 if centre else 6]
    nov = AENovelty(2, hidden=(2,), archive_size=20, archive_order="mirrored")
    nov.add(generation, centre=centre)
    assert nov.archive.ordered()[:, 0].tolist() == [0, 4, 8, 2, 6, 10] + ([12] if centre else [])


@pytest.mark.parametrize("centre", [True, False])
def test_an_unpaired_last_member_stays_in_the_plus_block(centre):
    """An odd population (es.mirrored=false): member 4 is a +eps member with no partner, and the
    centre, when given, still comes last; the centre flag alone says which row is the centre."""
    generation = np.arange(12.0).reshape(6, 2)[: 6 if centre else 5]
    nov = AENovelty(2, hidden=(2,), archive_size=20, archive_order="mirrored")
    nov.add(generation, centre=centre)
    assert nov.archive.ordered()[:, 0].tolist() == [0, 4, 8, 2, 6] + ([10] if centre else [])


def test_a_checkpoint_records_the_configured_learning_rate():
    """The AE's own optimiser only holds the Adam state (update_many steps a stacked one at lr),
    but what a checkpoint saves of it says the lr the run was configured with."""
    state = AENovelty(3, lr=0.05, seed=0).state_dict()
    assert state["optimizer"]["param_groups"][0]["lr"] == 0.05
