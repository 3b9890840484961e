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


# --- each statistic against an independent computation (what the figures and report print) ---

def _percentile_bootstrap(samples, statistic, seed=stats.BOOTSTRAP_SEED, n=stats.N_RESAMPLES, level=95.0):
    """The percentile bootstrap by hand: each sample resampled with replacement, in turn, from one
    seeded generator (the order scipy.stats.bootstrap draws in)."""
    rng = np.random.default_rng(seed)
    idx = [rng.integers(0, len(s), (n, len(s))) for s in samples]
    values = np.array([statistic(*(s[i[r]] for s, i in zip(samples, idx))) for r in range(n)])
    return tuple(np.percentile(values, [50 - level / 2, 50 + level / 2]))


def test_iqm_is_the_mean_of_the_middle_half_and_nan_without_a_warning_when_empty():
    import warnings

    assert stats.iqm([8, 1, 7, 2, 6, 3, 5, 4]) == pytest.approx(4.5)  # (3 + 4 + 5 + 6) / 4
    assert stats.iqm([1, 2, 3, 1000]) == pytest.approx(2.5)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert np.isnan(stats.iqm([]))


def test_bootstrap_ci_is_the_95_percent_percentile_bootstrap_of_the_mean_over_finite_seeds():
    x = np.random.default_rng(7).normal(10.0, 3.0, 7)
    assert stats.bootstrap_ci(x) == pytest.approx(_percentile_bootstrap([x], np.mean), abs=1e-12)
    assert stats.bootstrap_ci(np.r_[x, np.nan, np.inf]) == stats.bootstrap_ci(x)
    assert stats.bootstrap_ci(x, np.median) == pytest.approx(_percentile_bootstrap([x], np.median), abs=1e-12)
    pair = np.array([1.0, 3.0])  # two seeds already have an interval
    assert stats.bootstrap_ci(pair) == pytest.approx(_percentile_bootstrap([pair], np.mean), abs=1e-12)
    assert stats.bootstrap_ci([4.0]) == (4.0, 4.0) and stats.bootstrap_ci([2.5, 2.5, 2.5]) == (2.5, 2.5)
    assert all(np.isnan(v) for v in stats.bootstrap_ci([np.nan])) and all(np.isnan(v) for v in stats.bootstrap_ci([]))


def test_diff_ci_is_the_percentile_bootstrap_of_the_difference_of_means():
    rng = np.random.default_rng(8)
    a, b = rng.normal(5.0, 2.0, 6), rng.normal(3.0, 1.0, 5)
    d, lo, hi = stats.diff_ci(a, b)
    assert d == pytest.approx(a.mean() - b.mean())
    assert (lo, hi) == pytest.approx(_percentile_bootstrap([a, b], lambda x, y: x.mean() - y.mean()), abs=1e-12)
    d, lo, hi = stats.diff_ci([1.0], [0.0, 2.0])
    assert d == 0.0 and np.isnan(lo) and np.isnan(hi)


def test_both_bootstrap_intervals_are_at_the_module_s_confidence_level(monkeypatch):
    """CONFIDENCE sets the level of every interval, not scipy's default (which is also 0.95)."""
    rng = np.random.default_rng(10)
    x, a, b = rng.normal(10.0, 3.0, 7), rng.normal(5.0, 2.0, 6), rng.normal(3.0, 1.0, 5)
    monkeypatch.setattr(stats, "CONFIDENCE", 0.5)
    assert stats.bootstrap_ci(x) == pytest.approx(_percentile_bootstrap([x], np.mean, level=50.0), abs=1e-12)
    assert stats.diff_ci(a, b)[1:] == pytest.approx(
        _percentile_bootstrap([a, b], lambda x, y: x.mean() - y.mean(), level=50.0), abs=1e-12)


def test_band_is_the_seed_mean_with_a_bootstrap_over_seeds_per_column():
    v = np.random.default_rng(9).normal(0.0, 1.0, (5, 3))
    v[1, 2] = np.nan  # a seed missing a generation: left out of that column's mean
    mean, lo, hi = stats.band(v)
    np.testing.assert_allclose(mean, np.nanmean(v, axis=0))
    rng = np.random.default_rng(stats.BOOTSTRAP_SEED)
    idx = rng.integers(0, 5, size=(stats.N_RESAMPLES // 4, 5))
    want = np.nanpercentile(np.nanmean(v[idx], axis=1), [2.5, 97.5], axis=0)
    np.testing.assert_allclose(lo, want[0]) and np.testing.assert_allclose(hi, want[1])
    assert np.all(lo < mean) and np.all(mean < hi)
    column = v[:, :1]  # one generation: still a band over the seeds
    assert stats.band(column)[1][0] == pytest.approx(want[0][0]) and stats.band(column)[2][0] == pytest.approx(want[1][0])
    two = v[:2]  # two seeds already make a band
    assert np.all(stats.band(two)[1] <= stats.band(two)[0]) and np.any(stats.band(two)[1] < stats.band(two)[0])
    one = np.array([[1.0, 2.0, 3.0]])
    for got in stats.band(one):
        np.testing.assert_array_equal(got, one[0])
    m, lo1, hi1 = stats.band(one)
    lo1[0] = 99.0
    assert m[0] == 1.0 and hi1[0] == 1.0  # three arrays, not one shared


def test_paired_t_ci_is_the_t_interval_of_the_mean_difference():
    from scipy import stats as sp

    d = np.array([2.0, 1.0, 3.5, 0.5, 2.5])
    mean, lo, hi = stats.paired_t_ci(d)
    want = sp.t.interval(0.95, d.size - 1, loc=d.mean(), scale=sp.sem(d))
    assert mean == pytest.approx(d.mean()) and (lo, hi) == pytest.approx(want)
    assert stats.paired_t_ci(d, 0.5)[1:] == pytest.approx(sp.t.interval(0.5, d.size - 1, loc=d.mean(), scale=sp.sem(d)))
    mean, lo, hi = stats.paired_t_ci([3.0])
    assert mean == 3.0 and np.isnan(lo) and np.isnan(hi)
    assert all(np.isnan(v) for v in stats.paired_t_ci([]))


def test_welch_interval_against_scipy_and_its_edges():
    from scipy import stats as sp

    a, b = np.array([3.0, 9.0, 5.0, 6.0]), np.array([1.0, 2.0, 2.0, 5.0, 4.0])
    d, lo, hi = stats.welch_diff_ci(a, b)
    res = sp.ttest_ind(a, b, equal_var=False).confidence_interval(0.95)
    assert d == pytest.approx(a.mean() - b.mean()) and (lo, hi) == pytest.approx((res.low, res.high))
    assert stats.welch_diff_ci([2.0, 2.0], [1.0, 1.0]) == (1.0, 1.0, 1.0)  # no spread: a point
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # one seed in either arm: no interval, and no variance of one value computed
        for one, two in (([2.0], [1.0, 3.0]), ([1.0, 3.0], [2.0])):
            d, lo, hi = stats.welch_diff_ci(one, two)
            assert d == 0.0 and np.isnan(lo) and np.isnan(hi)


def test_loglog_slope_is_the_power_of_a_power_law():
    sizes = np.array([10.0, 100.0, 1000.0])
    assert stats.loglog_slope(sizes, 3.0 * sizes**0.5) == pytest.approx(0.5)
    assert stats.loglog_slope(sizes, 2.0 * sizes**2) == pytest.approx(2.0)
    assert stats.loglog_slope([10, 100, 1000], [1, 10, 100]) == pytest.approx(1.0)  # integers too


@pytest.mark.parametrize("alpha, paired, n", [(0.05, True, 5), (0.0625, True, 4), (0.0624, True, 5),
                                              (0.05, False, 3), (0.0499, False, 4), (0.1, False, 3), (1 / 70, False, 4),
                                              (0.0142, False, 5), (1.0, True, 1)])
def test_the_exact_tests_floor_is_the_fewest_seeds_that_can_reach_alpha(alpha, paired, n):
    """Paired: the smallest p of n seeds is 1/2^n; two samples of n: 1/C(2n, n)."""
    assert stats.permutation_floor(alpha, paired) == n


def test_a_test_names_an_alternative_it_does_not_know():
    with pytest.raises(ValueError, match=r"^alternative='LESS': allowed are greater, less$"):
        stats.sign_flip_p([1.0, 2.0], "LESS")
    with pytest.raises(ValueError, match=r"^alternative='two-sided': allowed are greater, less$"):
        stats.permutation_p([1.0, 2.0], [0.0, 1.0], "two-sided")


def test_two_seeds_already_have_a_paired_interval():
    mean, lo, hi = stats.paired_t_ci([1.0, 3.0])
    assert mean == 2.0 and np.isfinite(lo) and np.isfinite(hi) and lo < 2.0 < hi


def test_the_sign_flip_p_is_exact_to_16_seeds_and_sampled_from_its_seed_beyond():
    import itertools

    d = np.random.default_rng(2).normal(0.3, 1.0, 16)
    flips = np.array(list(itertools.product((1.0, -1.0), repeat=16)))
    assert stats.sign_flip_p(d, "greater") == np.mean(flips @ d >= d.sum() - 1e-12)
    assert stats.sign_flip_p([2.0], "greater") == 0.5 and stats.sign_flip_p([2.0], "less") == 1.0
    d17 = np.r_[d, 0.7]
    signs = np.random.default_rng(stats.PERMUTATION_SEED).choice([-1.0, 1.0], size=(stats.N_PERMUTATIONS, 17))
    hits = np.count_nonzero(signs @ d17 >= d17.sum() - 1e-12 * max(1.0, abs(d17.sum())))
    assert stats.sign_flip_p(d17, "greater") == (hits + 1) / (stats.N_PERMUTATIONS + 1)


def test_no_seeds_give_no_interval_and_no_warning():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # numpy warns on the mean of nothing
        assert all(np.isnan(stats.paired_t_ci([])))


def test_two_runs_per_arm_already_have_a_bootstrap_interval():
    d, lo, hi = stats.diff_ci([1.0, 2.0], [0.0, 0.5])
    assert d == 1.25 and np.isfinite(lo) and np.isfinite(hi) and lo <= d <= hi
    d, lo, hi = stats.diff_ci([0.0, 0.5], [1.0, 2.0])
    assert d == -1.25 and np.isfinite(lo) and np.isfinite(hi)


def _t_power(effect, var, paired, n, alpha=0.05):
    """A one-sided t test's power by its textbook formula: noncentral t with df n - 1 (paired) or
    2n - 2 (two arms of n), noncentrality effect / sqrt(var / n) or effect / sqrt(2 var / n)."""
    import scipy.stats as st

    df = n - 1 if paired else 2 * n - 2
    ncp = effect / np.sqrt(var / n if paired else 2 * var / n)
    return st.nct.sf(st.t.ppf(1 - alpha, df), df, ncp)


@pytest.mark.parametrize("paired", [True, False])
@pytest.mark.parametrize("effect, var", [(1.0, 1.0), (0.4, 2.0), (3.0, 0.5)])
def test_t_power_n_is_the_first_n_with_the_power_asked(paired, effect, var):
    n = stats.t_power_n(effect, var, paired, 0.05)
    assert _t_power(effect, var, paired, n) >= 0.8
    assert n == 2 or _t_power(effect, var, paired, n - 1) < 0.8


def test_t_power_n_edges_no_spread_a_sure_effect_and_too_many_seeds():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert stats.t_power_n(1.0, 0.0, True, 0.05) == 2  # no spread: the smallest sample decides
    assert stats.t_power_n(100.0, 1.0, True, 0.05) == 2
    n = stats.t_power_n(0.3, 1.0, True, 0.05)
    assert stats.t_power_n(0.3, 1.0, True, 0.05, most=n) == n and stats.t_power_n(0.3, 1.0, True, 0.05, most=n - 1) is None


def test_the_t_search_stops_at_1000_seeds_as_the_report_says():
    """The report's seeds_needed reads "->1000" past the search: an effect that needs 1,001 seeds
    has no answer at the default bound, the exact test's search neither."""
    from nsbench.analysis import verdicts

    effect = 0.07865  # paired, unit variance: 1,001 seeds for 80% power at one-sided 5%
    assert stats.t_power_n(effect, 1.0, True, 0.05, most=2000) == 1001
    assert stats.t_power_n(effect, 1.0, True, 0.05) is None
    z = np.array([-1.3, -0.4, 0.2, 0.6, 0.9])
    d = (z - z.mean()) / z.std(ddof=1)  # per-seed differences of variance 1
    assert verdicts.power_seeds(d, np.zeros(5), True, effect, 0.05)[0] is None
    assert verdicts.power_seeds(d, np.zeros(5), True, effect, 0.05, most=2000)[0] == 1001  # a bound of the caller's


def test_the_flip_tolerance_is_for_float_reordering_only():
    """A flip whose sum is 1.5e-12 below the observed one (two seeds, 1 and 0.75e-12) is below it:
    the 1e-12 tolerance (relative beyond 1) only absorbs the rounding of a reordered sum."""
    d = np.array([1.0, 0.75e-12])
    assert stats.sign_flip_p(d, "greater") == 1 / 4 and stats.sign_flip_p(-d, "less") == 1 / 4
    # a flip 0.8e-12 below is within it, exactly and sampled (a flipped sign of -2 would put it 1.2e-12 below)
    assert stats.sign_flip_p([1.0, 0.4e-12], "greater") == 1 / 2
    assert stats.sign_flip_p(np.r_[1.0, np.zeros(16), 0.4e-12], "greater") > 0.45
    # a statistic exactly tol from the observed one counts (5e-13 and its flip are 1e-12 apart)
    assert stats.sign_flip_p([5e-13], "greater") == 1.0 and stats.sign_flip_p([-5e-13], "less") == 1.0


def test_permutation_p_of_an_empty_arm_is_nan_and_of_one_seed_is_exact():
    assert np.isnan(stats.permutation_p([], [1.0, 2.0], "greater"))
    assert np.isnan(stats.permutation_p([1.0, 2.0], [], "greater"))
    assert stats.permutation_p([3.0], [1.0, 2.0], "greater") == pytest.approx(1 / 3)  # 3 relabellings, the observed the largest
    assert stats.permutation_p([1.0, 2.0], [3.0], "less") == pytest.approx(1 / 3)


def test_relabellings_are_enumerated_up_to_exactly_the_limit():
    """C(na + nb, na) = EXACT_RELABELLINGS is still exact: one seed against 19,999 has 20,000
    relabellings, and the observed, the 3rd largest of them, gives p = 3/20,000 exactly."""
    assert stats.EXACT_RELABELLINGS == 20_000
    assert stats.relabelling_is_exact(1, 19_999) and not stats.relabelling_is_exact(1, 20_000)
    assert stats.relabelling_is_exact(8, 8) and not stats.relabelling_is_exact(9, 9)  # 12,870 and 48,620
    b = np.arange(19_999, dtype=np.float64)
    assert stats.permutation_p([19_996.5], b, "greater") == 3 / 20_000  # 19,998, 19,997 and itself


def test_the_sampled_permutation_p_is_the_same_on_every_call():
    rng = np.random.default_rng(5)
    a, b = rng.normal(0.3, 1, 12), rng.normal(0, 1, 12)  # C(24, 12) relabellings: sampled
    assert stats.permutation_p(a, b, "greater") == stats.permutation_p(a, b, "greater")
    assert 0 < stats.permutation_p(a, b, "greater") < 1


def test_the_observed_flip_counts_however_its_sum_rounds():
    """Large per-seed differences: the all-plus flip's matrix product may round its sum apart
    from d.sum(); it is the observed statistic itself and must count (p is then exactly 1/2^n)."""
    d = np.array([262350.5221, 299192.6523, 814411.5149, 92824.0262, 600500.4254, 728831.9663, 188713.1723,
                  56091.4807, 275694.3985])  # here the product's sum is 4.7e-10 below d.sum()
    assert (stats._signs(9) @ d)[0] < d.sum()
    assert stats.sign_flip_p(d, "greater") == 1 / 2**9
    assert stats.sign_flip_p(-d, "less") == 1 / 2**9


def test_float32_and_integer_scores_give_what_their_float64_values_give():
    """Every statistic that takes scores works on their float64 values (stats.float64): float32
    metrics or integer returns must not run the arithmetic in their own precision."""
    from nsbench.analysis import verdicts

    a32 = np.array([0.1, 0.7, 1.3, 2.9, 0.35], dtype=np.float32)
    b32 = np.array([0.3, 0.2, 1.1, 2.2, 0.15], dtype=np.float32)
    a64, b64 = a32.astype(np.float64), b32.astype(np.float64)
    d32 = (a32 - b32).astype(np.float32)  # per-seed differences as a float32 column holds them
    d64 = d32.astype(np.float64)
    for f, args32, args64 in (
            (stats.diff_ci, (a32, b32), (a64, b64)),
            (stats.welch_diff_ci, (a32, b32), (a64, b64)),
            (stats.paired_t_ci, (d32,), (d64,)),
            (lambda d: stats.sign_flip_p(d, "greater"), (d32,), (d64,)),
            (lambda a, b: stats.permutation_p(a, b, "greater"), (a32, b32), (a64, b64)),
            (lambda a, b: verdicts.power_seeds(a, b, True, 0.2, 0.05), (a32, b32), (a64, b64))):
        assert f(*args32) == f(*args64), f
    assert stats.float64(np.array([1, 2]), [3])[0].dtype == np.float64
    assert stats.diff_ci(np.array([1, 2, 3]), np.array([0, 1, 1])) == stats.diff_ci([1.0, 2.0, 3.0], [0.0, 1.0, 1.0])
