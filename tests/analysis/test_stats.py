import numpy as np
import pytest

from nsbench.analysis import stats


def test_bootstrap_is_deterministic():
    x = np.arange(10.0)
    assert stats.bootstrap_ci(x) == stats.bootstrap_ci(x)
    assert stats.iqm([1, 2, 3, 4, 100, -100, 2.5, 2.5]) == pytest.approx(2.5)
