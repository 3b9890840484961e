"""The behaviour archives (nsbench/novelty/archive.py): what each keeps, in which order, and what a
checkpoint restores."""

import numpy as np
import pytest

from nsbench.novelty.archive import FirstArchive, FIFOArchive


def rows(start, n, dim=2):
    return np.arange(start, start + n, dtype=float)[:, None] * np.ones(dim)


def test_fifo_keeps_the_newest_rows_oldest_first_across_wraps():
    a = FIFOArchive(5, 2)
    a.add(rows(0, 3))
    assert len(a) == 3 and a.ordered()[:, 0].tolist() == [0, 1, 2]
    a.add(rows(3, 4))  # wraps: 0 and 1 leave
    assert len(a) == 5 and a.ordered()[:, 0].tolist() == [2, 3, 4, 5, 6]
    assert sorted(a.data[:, 0].tolist()) == [2, 3, 4, 5, 6]
    a.add(rows(7, 5))  # exactly the capacity at once: all of them
    assert a.ordered()[:, 0].tolist() == [7, 8, 9, 10, 11]
    a.add(rows(12, 8))  # more than the capacity at once: the newest 5
    assert a.ordered()[:, 0].tolist() == [15, 16, 17, 18, 19]


def test_first_keeps_the_first_rows_ever_and_ignores_the_rest():
    a = FirstArchive(5, 2)
    a.add(rows(0, 3))
    a.add(rows(3, 4))
    a.add(rows(7, 2))
    assert len(a) == 5 and a.ordered()[:, 0].tolist() == [0, 1, 2, 3, 4]


@pytest.mark.parametrize("cls", [FIFOArchive, FirstArchive])
def test_a_checkpoint_restores_the_rows_in_order_and_what_comes_next(cls):
    a = cls(4, 2)
    a.add(rows(0, 6))
    b = cls(4, 2)
    b.load_state_dict(a.state_dict())
    a.add(rows(6, 3))
    b.add(rows(6, 3))
    np.testing.assert_array_equal(a.ordered(), b.ordered())


@pytest.mark.parametrize("generations", [1, 2, 3, 4])  # 3 rows each into 4 slots: head 3, 2, 1, 0
def test_a_checkpoint_restores_the_rows_where_they_lay(generations):
    """`.data` as it lay before the checkpoint: the AE draws its minibatches by index into it, so rows
    restored in another order would be other minibatches (a resumed run on other numbers)."""
    a = FIFOArchive(4, 2)
    for g in range(generations):
        a.add(rows(3 * g, 3))
    added = 3 * generations
    b = FIFOArchive(4, 2)
    b.load_state_dict(a.state_dict())
    np.testing.assert_array_equal(b.data, a.data)
    a.add(rows(added, 3))
    b.add(rows(added, 3))
    np.testing.assert_array_equal(b.data, a.data)


def test_a_capacity_below_one_is_refused_naming_it():
    with pytest.raises(ValueError) as e:
        FIFOArchive(0, 3)
    assert str(e.value) == "archive capacity=0: must be >= 1"
