import numpy as np
import pytest
from nsbench.analysis import stats


def test_bootstrap_is_deterministic():
    x = np.arange(10.0)
    assert stats.bootstrap_ci(x) == stats.bootstrap_ci(x)
    assert stats.iqm([1, 2, 3, 4, 100, -100, 2.5, 2.5]) == pytest.approx(2.5)


@pytest.mark.parametrize("n", [3, 5, 10])
def test_welch_interval_covers_the_true_difference_at_few_seeds(n):
    """Known normal arms (unequal spreads): the nominal 95% interval must cover the true
    difference at least 90% of the time, at n = 3, 5 and 10 runs per arm."""
    rng = np.random.default_rng(n)
    covered = 0
    for _ in range(2000):
        a, b = rng.normal(10.0, 4.0, n), rng.normal(7.0, 1.5, n)
        _, lo, hi = stats.welch_diff_ci(a, b)
        covered += lo <= 3.0 <= hi
    assert covered / 2000 >= 0.90


def test_the_percentile_bootstrap_would_under_cover_at_three_seeds():
    """Why the report moved to Welch: at n = 3 the bootstrap's interval is too narrow."""
    rng = np.random.default_rng(0)
    hits = {"welch": 0, "bootstrap": 0}
    for _ in range(200):
        a, b = rng.normal(10.0, 4.0, 3), rng.normal(7.0, 1.5, 3)
        hits["welch"] += stats.welch_diff_ci(a, b)[1] <= 3.0 <= stats.welch_diff_ci(a, b)[2]
        _, lo, hi = stats.diff_ci(a, b)
        hits["bootstrap"] += lo <= 3.0 <= hi
    assert hits["bootstrap"] / 200 < 0.85 < hits["welch"] / 200


def test_loglog_slope_tells_flat_from_linear():
    sizes = np.array([1e3, 1e4, 1e5, 1e6])
    assert stats.loglog_slope(sizes, 2e-3 * sizes) == pytest.approx(1.0)
    assert abs(stats.loglog_slope(sizes, [0.2, 0.21, 0.19, 0.2])) < 0.1


def test_aggregates_follow_rliables_definitions():
    from nsbench.analysis import aggregates

    x = np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0], [7.0, 8.0]])  # 4 runs x 2 tasks
    assert aggregates.iqm(x) == pytest.approx(4.5)  # trimmed mean of the 8 scores' middle half
    assert aggregates.probability_of_improvement(x + 100, x) == 1.0
    assert aggregates.probability_of_improvement(x, x) == 0.5  # ties count a half
    est, lo, hi = aggregates.interval(aggregates.mean, x)
    assert est == 4.5 and lo < est < hi
    share, lo, hi = aggregates.performance_profile(x, np.array([0.0, 4.5, 10.0]))
    assert share.tolist() == [1.0, 0.5, 0.0] and (lo <= share).all() and (share <= hi).all()
