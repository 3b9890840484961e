import numpy as np
import pytest

from nsbench.method.es import ES
from nsbench.method.optim import OPTIMIZERS, SGD, Adam
from nsbench.method.shaping import centred_ranks


def test_mirrored_pairs():
    es = ES(np.zeros(4), seed=0, population=6)
    eps = es.ask(0)
    np.testing.assert_array_equal(eps[0::2], -eps[1::2])
    assert not np.array_equal(eps, es.ask(1))
    np.testing.assert_array_equal(eps, es.ask(0))  # a generation's noise is a pure function of (seed, gen)


def test_adding_members_does_not_shift_others():
    small, big = ES(np.zeros(3), seed=5, population=4), ES(np.zeros(3), seed=5, population=8)
    np.testing.assert_array_equal(small.ask(2), big.ask(2)[:4])


@pytest.mark.parametrize("optimizer,lr", [("sgd", 0.05), ("adam", 0.05)])
def test_es_improves_a_quadratic(optimizer, lr):
    target = np.linspace(-1, 1, 10)
    es = ES(np.zeros(10), seed=0, sigma=0.1, population=20, optimizer=OPTIMIZERS[optimizer](lr=lr))
    f = lambda x: -np.sum((x - target) ** 2, axis=-1)
    start = f(es.theta)
    for g in range(300):
        eps = es.ask(g)
        es.tell(eps, centred_ranks(f(es.candidates(eps))))
    assert f(es.theta) > 0.05 * start  # loss cut by more than 95%


def test_one_layer_update_perturbs_one_layer():
    slices = [slice(0, 3), slice(3, 5)]
    es = ES(np.zeros(5), seed=0, population=4, update="one_layer", layer_slices=slices)
    eps = es.ask(0)
    nonzero = np.flatnonzero(np.abs(eps).sum(0))
    assert nonzero.tolist() in ([0, 1, 2], [3, 4])


def test_odd_population_with_mirroring_rejected():
    with pytest.raises(ValueError, match="population=5"):
        ES(np.zeros(2), seed=0, population=5)


def test_sgd_step_is_the_papers_update():
    """theta_{k+1} = theta_k + alpha/(n sigma) sum_i s_i eps_i, exactly."""
    es = ES(np.zeros(3), seed=1, sigma=0.2, population=4, optimizer=SGD(lr=0.5))
    eps = es.ask(0)
    scores = np.array([0.5, -0.5, 1 / 6, -1 / 6])
    es.tell(eps, scores)
    np.testing.assert_allclose(es.theta, 0.5 / (4 * 0.2) * eps.T @ scores)


def test_adam_state_round_trips_through_es_state_dict():
    a = ES(np.zeros(3), seed=0, population=4, optimizer=Adam(lr=0.1))
    for g in range(3):
        a.tell(a.ask(g), np.array([0.5, -0.5, 0.1, -0.1]))
    b = ES(np.zeros(3), seed=0, population=4, optimizer=Adam(lr=0.1))
    b.load_state_dict(a.state_dict())
    for es in (a, b):
        es.tell(es.ask(3), np.array([0.5, -0.5, 0.1, -0.1]))
    np.testing.assert_array_equal(a.theta, b.theta)
    assert b.optimizer.t == 4


def test_checkpoints_from_before_the_optimiser_split_still_load():
    """Older checkpoints kept Adam's moments beside theta; a resumed run reads them."""
    es = ES(np.zeros(2), seed=0, population=2, optimizer=Adam(lr=0.1))
    es.load_state_dict({"theta": np.ones(2), "m": np.full(2, 0.5), "v": np.full(2, 0.25), "t": 7})
    assert es.optimizer.t == 7 and es.optimizer.m.tolist() == [0.5, 0.5] and es.theta.tolist() == [1.0, 1.0]


def test_authors_update_replays_their_sgd_that_never_zeroes_grad():
    """core_components/models.py PyTorchModel.step_layer at 612a1c7: the drawn layer's gradient
    is written into its .grad, then torch.optim.SGD over all parameters steps; no zero_grad, so
    every layer drawn before is stepped again with its last gradient."""
    import torch

    slices = [slice(0, 3), slice(3, 5), slice(5, 6)]
    es = ES(np.zeros(6), seed=4, sigma=0.1, population=4, optimizer=SGD(lr=0.5), layer_slices=slices,
            update="authors")
    params = [torch.zeros(3, dtype=torch.float64, requires_grad=True),
              torch.zeros(2, dtype=torch.float64, requires_grad=True),
              torch.zeros(1, dtype=torch.float64, requires_grad=True)]
    sgd = torch.optim.SGD(params, lr=0.5)
    scores = np.array([0.5, -0.5, 1 / 6, -1 / 6])
    for g in range(6):
        eps = es.ask(g)
        layer = [i for i, sl in enumerate(slices) if np.abs(eps[:, sl]).sum() > 0][0]
        grad = eps.T @ scores / (4 * 0.1)
        params[layer].grad = torch.as_tensor(-grad[slices[layer]])  # their step_layer(name, -gradients)
        sgd.step()
        es.tell(eps, scores)
        np.testing.assert_allclose(es.theta, torch.cat([p.detach() for p in params]).numpy(), rtol=0, atol=1e-12)


def test_one_layer_update_steps_only_the_drawn_layer():
    slices = [slice(0, 3), slice(3, 5)]
    es = ES(np.zeros(5), seed=0, population=4, update="one_layer", layer_slices=slices)
    for g in range(4):
        before = es.theta.copy()
        eps = es.ask(g)
        es.tell(eps, np.array([0.5, -0.5, 0.2, -0.2]))
        moved = np.flatnonzero(es.theta != before).tolist()
        assert moved in ([0, 1, 2], [3, 4])


def test_the_drawn_layer_comes_from_its_own_stream_cell_so_old_seeds_draw_the_same_layers():
    """seeding: (seed, generation, member 0, LAYER_CHOICE); a published run's layer sequence
    depends on that cell and nothing else."""
    from nsbench.core import seeding

    slices = [slice(0, 2), slice(2, 3), slice(3, 5), slice(5, 6)]
    es = ES(np.zeros(6), seed=4, population=4, update="one_layer", layer_slices=slices)
    for g in range(12):
        want = slices[seeding.rng(4, g, 0, seeding.LAYER_CHOICE).integers(4)]
        assert np.flatnonzero(es.layer_mask(g)).tolist() == list(range(want.start, want.stop))


def test_candidates_are_theta_plus_sigma_times_each_perturbation():
    es = ES(np.array([1.0, -2.0]), seed=0, population=4, sigma=0.5)
    eps = np.array([[1.0, 2.0], [-1.0, -2.0], [4.0, 0.0], [-4.0, 0.0]])
    np.testing.assert_array_equal(es.candidates(eps), [[1.5, -1.0], [0.5, -3.0], [3.0, -2.0], [-1.0, -2.0]])


def test_the_defaults_are_the_papers_and_bad_options_are_named():
    es = ES(np.zeros(3), seed=0)
    assert (es.sigma, es.population, es.mirrored, es.weight_decay, es.update) == (0.1, 50, True, 0.0, "full")
    with pytest.raises(ValueError, match=r"^update='some': allowed are full, one_layer, authors$"):
        ES(np.zeros(3), seed=0, update="some")
    with pytest.raises(ValueError, match=r"^update='one_layer' needs the policy's layer slices$"):
        ES(np.zeros(3), seed=0, update="one_layer")
    with pytest.raises(ValueError, match=r"^scores has shape \(3,\), expected \(50,\)$"):
        es.tell(es.ask(0), np.zeros(3))
    theta = np.ones(3)
    ES(theta, seed=0).tell(np.ones((50, 3)), np.ones(50))
    assert theta.tolist() == [1.0, 1.0, 1.0]  # the caller's array is copied, never stepped


def test_unmirrored_members_each_draw_their_own_stream_cell():
    from nsbench.core import seeding

    es = ES(np.zeros(4), seed=9, population=3, mirrored=False)
    eps = es.ask(2)
    want = np.stack([seeding.rng(9, 2, i, seeding.PERTURBATION).standard_normal(4) for i in range(3)])
    np.testing.assert_array_equal(eps, want)


def test_weight_decay_pulls_theta_towards_zero_in_the_step():
    es = ES(np.array([2.0, -4.0]), seed=0, population=2, sigma=0.5, weight_decay=0.1)
    eps = np.array([[1.0, 0.0], [-1.0, 0.0]])
    grad = es.tell(eps, np.array([1.0, -1.0]))
    np.testing.assert_allclose(grad, [2.0 - 0.2, 0.0 + 0.4])  # eps.T s / (n sigma) - wd theta
    np.testing.assert_allclose(es.theta, [2.0 + 0.01 * 1.8, -4.0 + 0.01 * 0.4])


@pytest.mark.parametrize("start", [[1, 2, 3], np.ones(3, dtype=np.float32)])
def test_an_integer_or_float32_start_is_stepped_in_float64(start):
    """theta is float64 whatever the caller's array holds, and so is what is kept beside it: the
    authors' update keeps each layer's last gradient in an array shaped like theta, which an
    integer start would make integer (every kept gradient truncated)."""
    kw = dict(seed=1, sigma=0.2, population=4, update="authors", layer_slices=[slice(0, 1), slice(1, 3)])
    es, want = ES(start, optimizer=SGD(lr=0.5), **kw), ES(np.array(start, dtype=np.float64), optimizer=SGD(lr=0.5), **kw)
    for g in range(3):
        for e in (es, want):
            e.tell(e.ask(g), np.array([0.3, -0.1, 0.7, 0.25]))
    assert es.theta.dtype == np.float64
    np.testing.assert_array_equal(es.theta, want.theta)


def test_float32_perturbations_and_scores_are_weighed_in_float64():
    """A caller's float32 eps and scores (a GPU evaluator's, say) give the step their float64
    values give: the scores are taken as float64, so the product with eps is float64."""
    rng = np.random.default_rng(3)
    eps32, s32 = rng.normal(size=(4, 3)).astype(np.float32), rng.normal(size=4).astype(np.float32)
    es, want = (ES(np.zeros(3), seed=1, sigma=0.2, population=4, optimizer=SGD(lr=0.5)) for _ in range(2))
    grad = es.tell(eps32, s32)
    np.testing.assert_array_equal(grad, want.tell(eps32.astype(np.float64), s32.astype(np.float64)))
    assert grad.dtype == np.float64 and es.theta.dtype == np.float64
