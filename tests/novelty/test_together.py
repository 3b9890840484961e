"""A fleet's runs score and train their novelty together (nsbench/novelty/together.py): every
run's scores, losses and state must be those it has alone, bit for bit, whatever mix of kinds,
options and archive fill the fleet holds."""

import copy

import numpy as np
import pytest
import torch

from nsbench.novelty import AENovelty, KNNNovelty, NoNovelty
from nsbench.novelty.together import score_together, update_together

DIM, POP = 6, 10
AE_OPTIONS = {
    "paper": dict(hidden=(16,), sparsity=0.25, archive_size=60, batch_size=20),
    "deep": dict(hidden=(16, 8), sparsity=0.5, archive_size=60, batch_size=20, reset_optimizer=True),
    "authors": dict(hidden=(12,), sparsity=0.5, archive_size=40, batch_size=15, mask="authors", loss="mse",
                    archive_policy="first", batch_order="fixed", epochs_per_generation=2, reset_per_pass=True),
    "epochs": dict(hidden=(12,), sparsity=0.5, archive_size=50, batch_size=16, epochs_per_generation=2),
}


def _fleet():
    """Scorers of every kind: some that batch with each other, some that cannot."""
    scorers = [AENovelty(DIM, seed=s, **AE_OPTIONS["paper"]) for s in range(3)]
    scorers += [AENovelty(DIM, seed=s, **AE_OPTIONS[name]) for s, name in enumerate(["deep", "deep", "authors", "authors", "epochs"])]
    scorers += [KNNNovelty(DIM, k=3, archive_size=45) for _ in range(3)]
    scorers += [KNNNovelty(DIM, k=3, archive_size=45, sequential=True, zero_until_k=True), NoNovelty()]
    return scorers


def _state(scorer):
    return scorer.state_dict()


def _equal(a, b) -> bool:
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(_equal(x, y) for x, y in zip(a, b))
    if isinstance(a, torch.Tensor):
        return torch.equal(a, b)
    if isinstance(a, np.ndarray):
        return np.array_equal(a, b)
    return a == b or (a != a and b != b)


def test_every_run_scores_and_trains_together_exactly_as_alone():
    alone, together = _fleet(), _fleet()
    rng = np.random.default_rng(0)
    late = {1, 9}  # these join two generations late: their archives and Adam steps lag behind
    for g in range(8):
        behaviors = [rng.normal(size=(POP + 1, DIM)) * (1 + i) for i in range(len(alone))]
        live = [i for i in range(len(alone)) if g >= 2 or i not in late]
        nov_alone = [alone[i].score(behaviors[i][:POP]) for i in live]
        nov_together = score_together([together[i] for i in live], [behaviors[i][:POP] for i in live])
        for i in live:
            alone[i].add(behaviors[i])
            together[i].add(behaviors[i])
        loss_alone = [alone[i].update() for i in live]
        loss_together = update_together([together[i] for i in live])
        assert _equal(nov_alone, nov_together), f"generation {g}: novelty differs"
        assert _equal(loss_alone, loss_together), f"generation {g}: loss differs"
    for i, (a, t) in enumerate(zip(alone, together)):
        assert _equal(_state(a), _state(t)), f"scorer {i}: state differs after training together"


def test_scorers_that_can_batch_are_batched():
    """The grouping does batch (else the test above passes trivially): 3 paper AEs, 2 deep, 2
    authors' and 1 epochs AE are 4 stacked groups; kNN (one matmul per run already) and ES alone."""
    from nsbench.novelty.together import _groups

    scorers = _fleet()
    for s in scorers:
        s.add(np.ones((POP + 1, DIM)))
    groups = _groups(scorers, lambda s, i: s.batch_key(np.zeros((POP, DIM))))
    assert sorted(len(idx) for cls, idx in groups if cls is not None) == [1, 2, 2, 3]
    assert sorted(i for cls, idx in groups if cls is None for i in idx) == [8, 9, 10, 11, 12]


def test_a_stacked_update_changes_each_model_only_by_its_own_loss():
    """Two AEs with the same seed and archive train to the same weights together, and a third
    with other data does not move them."""
    twins = [AENovelty(DIM, seed=4, **AE_OPTIONS["paper"]) for _ in range(2)]
    other = AENovelty(DIM, seed=4, **AE_OPTIONS["paper"])
    data = np.random.default_rng(1).normal(size=(30, DIM))
    for s in twins:
        s.add(data)
    other.add(data * 10 + 3)
    solo = copy.deepcopy(twins[0])
    solo.update()
    update_together([twins[0], other, twins[1]])
    for s in twins:
        assert _equal(s.model.state_dict(), solo.model.state_dict())
    assert not _equal(other.model.state_dict(), solo.model.state_dict())


@pytest.mark.parametrize("kind", ["ae", "knn"])
def test_empty_archives_score_and_train_as_alone(kind):
    make = (lambda: AENovelty(DIM, seed=0, **AE_OPTIONS["paper"])) if kind == "ae" else (lambda: KNNNovelty(DIM, k=3))
    scorers = [make(), make()]
    b = [np.ones((POP, DIM)), np.zeros((POP, DIM))]
    assert _equal(score_together(scorers, b), [make().score(x) for x in b])
    assert update_together(scorers) == [None, None]


@pytest.mark.parametrize("options", ["paper", "deep", "authors"])
def test_stacked_equals_alone_bit_for_bit_at_the_papers_sizes_and_several_fleet_sizes(options):
    """At the paper's sizes (BC dim 100, population 50, 100-unit codes) torch's vectorised exp gave a
    few elements of a 20-model sigmoid other last bits than the same model's alone (where its
    leftover elements fall depends on the tensor's size); the sigmoid is taken per model for that
    reason. Fleets of 3 and 20, two generations, every score and loss equal."""
    sizes = {"paper": dict(hidden=(100,), sparsity=0.25), "deep": dict(hidden=(100, 50), sparsity=0.5),
             "authors": dict(hidden=(100,), sparsity=0.25, mask="authors", loss="mse", archive_policy="first",
                             batch_order="fixed", epochs_per_generation=2, reset_per_pass=True)}[options]
    for runs in (3, 20):
        alone = [AENovelty(100, seed=s, **sizes) for s in range(runs)]
        together = [AENovelty(100, seed=s, **sizes) for s in range(runs)]
        rng = np.random.default_rng(runs)
        for _ in range(2):
            behaviors = [rng.normal(size=(51, 100)) * (1 + 0.1 * i) for i in range(runs)]
            scores = score_together(together, [b[:50] for b in behaviors])
            for a, t, b, s in zip(alone, together, behaviors, scores):
                assert np.array_equal(a.score(b[:50]), s)
                a.add(b)
                t.add(b)
            assert [a.update() for a in alone] == update_together(together)


def test_a_fleets_generation_step_is_each_scorers_score_add_update():
    """step_together (launcher=fleet) does what Trainer.novelty_step does for one run: score the
    population against the archive, archive population and centre, train the model."""
    from nsbench.novelty.together import step_together

    alone, together = _fleet(), _fleet()
    rng = np.random.default_rng(5)
    for g in range(3):
        behaviors = [rng.normal(size=(POP + 1, DIM)) for _ in alone]
        want = []
        for scorer, rows in zip(alone, behaviors):
            novelty = scorer.score(rows[:POP])
            scorer.add(rows)
            want.append((novelty, scorer.update()))
        got = step_together(together, [b[:POP] for b in behaviors], behaviors)
        assert _equal(got, want), f"generation {g}"
    for a, t in zip(alone, together):
        assert _equal(_state(a), _state(t))


def test_the_package_loads_each_scorer_on_first_use_and_names_what_it_lacks():
    import nsbench.novelty as novelty
    from nsbench.novelty import autoencoder, base, knn

    assert (novelty.AENovelty, novelty.KSparseAutoencoder, novelty.KNNNovelty, novelty.NoNovelty,
            novelty.NoveltyScorer) == (autoencoder.AENovelty, autoencoder.KSparseAutoencoder, knn.KNNNovelty,
                                       base.NoNovelty, base.NoveltyScorer)
    with pytest.raises(AttributeError, match=r"^module 'nsbench.novelty' has no attribute 'GANNovelty'$"):
        novelty.GANNovelty


def test_scoring_groups_runs_by_their_populations_shape_too(monkeypatch):
    """Runs of one architecture scoring populations of different sizes cannot be stacked: each
    size is its own group, and each group is scored in one call."""
    from nsbench.novelty import together

    scorers = [AENovelty(DIM, seed=s, **AE_OPTIONS["paper"]) for s in range(4)]
    for s in scorers:
        s.add(np.ones((POP + 1, DIM)))
    pops = [np.full((n, DIM), float(i)) for i, n in enumerate((POP, POP, 6, 6))]
    calls = []
    original = AENovelty.score_many

    def counted(group, behaviors):
        calls.append(len(group))
        return original(group, behaviors)

    monkeypatch.setattr(AENovelty, "score_many", staticmethod(counted))
    got = together.score_together(scorers, pops)
    monkeypatch.undo()
    assert sorted(calls) == [2, 2]
    assert _equal(got, [s.score(p) for s, p in zip(scorers, pops)])


class _OwnScorer:
    """A user's scorer with a model of its own and no batch_key: updated alone, its loss kept."""

    enabled = True

    def __init__(self, loss):
        self.loss, self.updates = loss, 0

    def update(self):
        self.updates += 1
        return self.loss


def test_training_batches_what_it_can_and_updates_every_other_scorer_alone(monkeypatch):
    from nsbench.novelty import together

    aes = [AENovelty(DIM, seed=s, **AE_OPTIONS["paper"]) for s in range(3)]
    for s in aes:
        s.add(np.random.default_rng(0).normal(size=(POP + 1, DIM)))
    own = [_OwnScorer(1.5), _OwnScorer(2.5)]
    calls = []
    original = AENovelty.update_many

    def counted(group):
        calls.append(len(group))
        return original(group)

    monkeypatch.setattr(AENovelty, "update_many", staticmethod(counted))
    losses = together.update_together([own[0], *aes, own[1]])
    assert calls == [3] and losses[0] == 1.5 and losses[-1] == 2.5
    assert [o.updates for o in own] == [1, 1] and all(isinstance(x, float) for x in losses[1:4])


def test_each_rows_episode_length_reaches_a_scorer_that_reads_it():
    """A sequence AE masks what a member did after its episode ended: in a fleet it must get its
    own rows' lengths when scoring and archiving, as alone (the held points here are noise, so a
    scorer that missed the lengths would read them)."""
    from nsbench.envs.behaviors import sample_steps
    from nsbench.novelty.sequence import SeqAENovelty
    from nsbench.novelty.together import step_together

    rng = np.random.default_rng(0)
    make = lambda: [SeqAENovelty(20, sample_steps(100, 10), hidden=4, seed=s, batch_size=8) for s in range(2)]  # noqa: E731
    alone, together = make(), make()
    pops = [rng.normal(size=(POP, 20)) for _ in range(2)]
    gens = [np.vstack([p, p[:1]]) for p in pops]
    steps = [rng.integers(5, 60, size=POP) for _ in range(2)]
    gen_steps = [np.append(s, s[0]) for s in steps]
    out = step_together(together, pops, gens, steps, gen_steps)
    for scorer, pop, gen, s, gs, (novelty, loss) in zip(alone, pops, gens, steps, gen_steps, out):
        np.testing.assert_array_equal(novelty, scorer.score(pop, s))
        scorer.add(gen, steps=gs)
        assert loss == scorer.update()
    for a, b in zip(alone, together):
        np.testing.assert_array_equal(a.archive.data, b.archive.data)
    assert not np.array_equal(out[0][0], make()[0].score(pops[0]))  # without the lengths the scores differ


# The fleet's process on backend=mjx steps its novelty with every core (nsbench.run.fleet.fleet_threads);
# a lone run uses one thread. Torch may split a matmul's sums over threads, so several threads
# against one: scores and losses within 1e-9 relative (float64 rounding, 1.1e-16, over sums of at
# most a few thousand terms, with a wide margin), not bit for bit.
THREADS_RTOL = 1e-9


def test_stacked_with_several_threads_equals_alone_with_one_within_float64_rounding():
    runs, before = 20, torch.get_num_threads()
    alone = [AENovelty(100, seed=s, hidden=(100,), sparsity=0.25) for s in range(runs)]
    together = [AENovelty(100, seed=s, hidden=(100,), sparsity=0.25) for s in range(runs)]
    rng = np.random.default_rng(3)
    try:
        for _ in range(3):
            behaviors = [rng.normal(size=(51, 100)) * (1 + 0.1 * i) for i in range(runs)]
            torch.set_num_threads(4)
            scores = score_together(together, [b[:50] for b in behaviors])
            for t, b in zip(together, behaviors):
                t.add(b)
            losses = update_together(together)
            torch.set_num_threads(1)
            for a, b, s in zip(alone, behaviors, scores):
                np.testing.assert_allclose(s, a.score(b[:50]), rtol=THREADS_RTOL, atol=0)
                a.add(b)
            np.testing.assert_allclose(losses, [a.update() for a in alone], rtol=THREADS_RTOL, atol=0)
    finally:
        torch.set_num_threads(before)
