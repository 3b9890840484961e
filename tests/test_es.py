import numpy as np
import pytest

from nsbench.es import ES, centred_ranks


def test_centred_ranks():
    np.testing.assert_allclose(centred_ranks([3.0, 1.0, 2.0]), [0.5, -0.5, 0.0])
    assert centred_ranks([1.0, 1.0, 1.0]).tolist() == [0.0, 0.0, 0.0]  # ties: no preference
    assert centred_ranks([-np.inf, 0.0, 1.0])[0] == -0.5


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
    es = ES(np.zeros(10), seed=0, sigma=0.1, lr=lr, population=20, optimizer=optimizer)
    f = lambda x: -np.sum((x - target) ** 2, axis=-1)
    start = f(es.theta)
    for g in range(300):
        eps = es.ask(g)
        es.tell(eps, centred_ranks(f(es.candidates(eps))))
    assert f(es.theta) > 0.05 * start  # loss cut by more than 95%


def test_layerwise_perturbs_one_layer():
    slices = [slice(0, 3), slice(3, 5)]
    es = ES(np.zeros(5), seed=0, population=4, layerwise=True, layer_slices=slices)
    eps = es.ask(0)
    nonzero = np.flatnonzero(np.abs(eps).sum(0))
    assert nonzero.tolist() in ([0, 1, 2], [3, 4])


def test_odd_population_with_mirroring_rejected():
    with pytest.raises(ValueError, match="population=5"):
        ES(np.zeros(2), seed=0, population=5)
