"""Verdicts: seeds as the unit, pairing, Holm, equivalence, power and exact permutation tests,
checked on hand-made arms and by simulation (the type-I error of every test the report uses)."""

import numpy as np
import pandas as pd
import pytest
from nsbench.analysis import aggregates, report, stats, verdicts


def _finals(values_a, values_b, seeds_a=None, seeds_b=None, key="m"):
    seeds_a = range(len(values_a)) if seeds_a is None else seeds_a
    seeds_b = range(len(values_b)) if seeds_b is None else seeds_b
    rows = [{key: "a", "seed": s, "final": v, "run_dir": f"a/{s}"} for s, v in zip(seeds_a, values_a)]
    rows += [{key: "b", "seed": s, "final": v, "run_dir": f"b/{s}"} for s, v in zip(seeds_b, values_b)]
    return pd.DataFrame(rows)


def _one(finals, expect=">", **kw):
    row = verdicts.compare(finals, {"m": "a"}, {"m": "b"}, expect, "a - b", **kw)
    return verdicts.family([row], [expect]).iloc[0]


def test_pooled_runs_count_as_their_seeds():
    """Claim 3's shape: 18 runs (3 layouts x 2 sparsities x 3 seeds) against 9 (3 layouts x 3
    seeds) are 3 seeds per arm, so no verdict, however large the difference."""
    rows = []
    for seed in range(3):
        for hidden in ("50", "100", "100,50"):
            for sp in (0.25, 0.5, 1.0):
                rows.append({"sparsity": sp, "hidden": hidden, "seed": seed, "final": 1000.0 if sp < 1 else 0.0,
                             "run_dir": f"{sp}/{hidden}/{seed}"})
    f = pd.DataFrame(rows)
    row = verdicts.compare(f, {"sparsity": [0.25, 0.5]}, {"sparsity": 1.0}, ">", "sparse - dense",
                           pooled=("sparsity", "hidden"))
    out = verdicts.family([row], [">"]).iloc[0]
    assert (out["seeds"], out["runs"]) == ("3 paired", "18 vs 9")
    assert out["verdict"].startswith("too few seeds")


@pytest.mark.parametrize("n, word", [(4, "too few seeds"), (5, "holds")])
def test_the_seed_threshold_is_five(n, word):
    base = np.arange(n) * 100.0
    assert _one(_finals(base + 1000, base))["verdict"].startswith(word)
    assert stats.MIN_SEEDS == 5


def test_identical_arms_say_so():
    x = [10.0, 20.0, 30.0, 40.0, 50.0]
    out = _one(_finals(x, x))
    assert out["verdict"] == verdicts.IDENTICAL


def test_a_constant_paired_shift_is_detected_where_an_unpaired_test_cannot():
    b = np.array([0.0, 400.0, 100.0, 300.0, 200.0])
    paired = _one(_finals(b + 1, b))
    assert paired["test"].startswith("paired") and paired["verdict"] == "holds"
    assert paired["p"] == pytest.approx(1 / 32)
    unpaired = _one(_finals(b + 1, b, seeds_a=range(5), seeds_b=range(5, 10)))
    assert unpaired["test"].startswith("permutation") and unpaired["verdict"] == "inconclusive"


def test_zero_spread_arms_are_decided_by_the_permutation_test_not_a_degenerate_interval():
    out = _one(_finals([1000.0] * 5, [999.0] * 5, seeds_a=range(5), seeds_b=range(5, 10)))
    assert np.isnan(out["ci_low"]) and np.isnan(out["ci_high"])
    assert out["p"] == pytest.approx(1 / 252) and out["verdict"] == "holds"


def test_holm_on_a_known_family():
    np.testing.assert_allclose(verdicts.holm([0.01, 0.04, 0.03, 0.2]), [0.04, 0.09, 0.09, 0.2])
    np.testing.assert_allclose(verdicts.holm([0.5, np.nan, 0.001]), [1.0, np.nan, 0.003])
    # the verdicts read the adjusted p: alone 0.031 holds, in a family of three it does not
    b = np.arange(5.0) * 100
    rows = [verdicts.compare(_finals(b + 1, b), {"m": "a"}, {"m": "b"}, ">", f"c{i}") for i in range(3)]
    t = verdicts.family(rows, [">"] * 3)
    assert (t["p"] == 1 / 32).all() and np.allclose(t["p_holm"], 3 / 32)
    assert (t["verdict"] == "inconclusive").all()


def test_equivalence_is_tested_not_assumed():
    rng = np.random.default_rng(0)
    wide = _one(_finals(rng.normal(0, 500, 5), rng.normal(0, 500, 5)), "=", margin=10.0)
    assert wide["ci_low"] < -10 and wide["ci_high"] > 10
    assert wide["verdict"] == "not shown equivalent"
    b = rng.normal(0, 100, 8)
    close = _one(_finals(b + rng.normal(0, 1, 8), b), "=", margin=10.0)
    assert close["verdict"] == "equivalent within +-10"
    far = _one(_finals(b + 1000 + rng.normal(0, 1, 8), b), "=", margin=10.0)
    assert far["verdict"] == "different"


@pytest.mark.parametrize("paired", [True, False])
def test_the_recommended_seeds_have_80_percent_power(paired):
    """Power of the verdict's own test (sign-flip or relabelling permutation) at the n the report
    recommends, when the effect and spread are the true ones."""
    effect, sd, alpha = 1.0, 1.6, 0.05
    n = stats.t_power_n(effect, sd**2, paired, alpha)
    rng = np.random.default_rng(1)
    hits, sims = 0, 400
    for _ in range(sims):
        if paired:
            p = stats.sign_flip_p(rng.normal(effect, sd, n), "greater", n_resamples=2000)
        else:
            p = stats.permutation_p(rng.normal(effect, sd, n), rng.normal(0, sd, n), "greater", n_resamples=2000)
        hits += p < alpha
    assert 0.75 <= hits / sims <= 0.85, (n, hits / sims)


def test_power_seeds_report_a_range_and_respect_the_exact_tests_floor():
    a, b = np.array([10.0, 12, 14, 11, 13]), np.array([8.0, 10, 12, 9, 11])
    n, lo, hi = verdicts.power_seeds(a, b, True, 2.0, 0.05 / 12)
    assert n >= stats.permutation_floor(0.05 / 12, True) == 8 and lo <= n <= hi


ARMS = {
    "normal": lambda rng, n: rng.normal(100.0, 30.0, n),
    "heavy-tailed": lambda rng, n: 100.0 + 30.0 * rng.standard_t(2, n),
    "two-valued (solved in 20% of seeds)": lambda rng, n: np.where(rng.random(n) < 0.2, 1000.0, 50.0),
}


@pytest.mark.parametrize("kind", list(ARMS))
@pytest.mark.parametrize("n", [3, 5, 10])
def test_type_one_error_stays_at_alpha_for_every_shape_of_data(kind, n):
    """Both arms from one distribution: the one-sided tests a verdict reads reject at most 5% of
    the time (+ three standard errors of the simulation), paired and unpaired."""
    rng = np.random.default_rng(n)
    draw, sims = ARMS[kind], 600
    rejected = {"paired": 0, "unpaired": 0}
    for _ in range(sims):
        a, b = draw(rng, n), draw(rng, n)
        rejected["unpaired"] += stats.permutation_p(a, b, "greater", n_resamples=1000) < 0.05
        rejected["paired"] += stats.sign_flip_p(a - b, "greater", n_resamples=1000) < 0.05
    bound = 0.05 + 3 * np.sqrt(0.05 * 0.95 / sims)
    assert rejected["paired"] / sims <= bound and rejected["unpaired"] / sims <= bound, rejected


def test_the_welch_interval_under_covers_two_valued_outcomes_as_the_report_says():
    """An arm that solves the task in 20% of its seeds (1000, else 50) against one that never does
    (50 +- 10): the true difference is 190, and at 3 seeds the nominal 95% interval covers it about
    half the time (most draws hold no solving seed at all)."""
    rng = np.random.default_rng(0)
    covered = 0
    for _ in range(1000):
        a, b = ARMS["two-valued (solved in 20% of seeds)"](rng, 3), rng.normal(50.0, 10.0, 3)
        _, lo, hi = stats.welch_diff_ci(a, b)
        covered += bool(lo <= 190.0 <= hi)
    assert covered / 1000 < 0.7
    assert "cover far less than 95%" in report.render("quick", [], None, None)


def test_nan_runs_are_excluded_and_named():
    f = _finals([1.0, 2, 3, 4, 5, float("nan")], [0.0, 1, 2, 3, 4, 5])
    out = _one(f)
    assert out["seeds"] == "5 paired" and out["excluded (not finite)"] == "a/5"


def test_two_runs_of_one_seed_and_configuration_are_an_error_naming_both():
    f = _finals([1.0, 2, 3, 4, 5], [0.0, 1, 2, 3, 4], seeds_a=[0, 1, 2, 3, 3])
    f.loc[4, "run_dir"] = "elsewhere/a/3"
    with pytest.raises(ValueError, match=r"two runs of one seed and configuration \(a/3, elsewhere/a/3\)"):
        _one(f)


def test_one_scale_clips_the_reference_to_the_runs_episode_cap():
    ref = pd.DataFrame([{"env": "inverted_pendulum", "method": "es", "best_final_mean": 5000.0},
                        {"env": "hopper", "method": "es", "best_final_mean": 1273.3}])
    m = pd.DataFrame([{"env.name": t, "env.max_episode_steps": 1000, "generation": 0, "centre_return": r}
                      for t, r in (("inverted_pendulum", 10.0), ("hopper", 20.0))])
    a = aggregates.anchors(m, ref).set_index("task")
    assert a.loc["inverted_pendulum", "reference"] == 1000.0 and a.loc["hopper", "reference"] == 1273.3
    assert a.loc["inverted_pendulum", "random"] == 10.0
    # a run that scores the cap is 1 on every task
    finals = pd.DataFrame([{"env.name": "inverted_pendulum", "method.name": "es", "seed": 0, "final": 1000.0,
                            "run_dir": "x"}, {"env.name": "hopper", "method.name": "es", "seed": 0, "final": 1273.3,
                                              "run_dir": "y"}])
    mats, tasks, missing = aggregates.normalised_matrices(finals, a["random"].to_dict(), a["reference"].to_dict())
    np.testing.assert_allclose(mats["es"], [[1.0, 1.0]])
    assert missing == []


def test_a_method_lacking_a_task_is_named_and_duplicates_are_an_error():
    rows = [{"env.name": t, "method.name": m, "seed": 0, "final": 1.0, "run_dir": f"{t}/{m}"}
            for t in ("hopper", "half_cheetah") for m in ("es", "ns_ae")]
    finals = pd.DataFrame(rows[:-1])  # ns_ae has no half_cheetah run
    mats, tasks, missing = aggregates.normalised_matrices(finals, {"hopper": 0.0, "half_cheetah": 0.0},
                                                          {"hopper": 2.0, "half_cheetah": 2.0})
    assert tasks == ["hopper"] and missing == [("ns_ae", "half_cheetah")]
    with pytest.raises(ValueError, match="two runs of one method, task and seed"):
        aggregates.normalised_matrices(pd.DataFrame(rows + rows[:1]), {"hopper": 0.0, "half_cheetah": 0.0},
                                       {"hopper": 2.0, "half_cheetah": 2.0})


def test_paired_probability_of_improvement_of_identical_runs_is_exactly_a_half():
    x = np.random.default_rng(0).normal(size=(5, 3))
    assert aggregates.paired_interval(aggregates.paired_probability_of_improvement, x, x) == (0.5, 0.5, 0.5)
    assert aggregates.paired_probability_of_improvement(x + 1, x) == 1.0


def test_claim_2_is_three_of_four_tasks_as_the_paper_words_it():
    from nsbench.analysis.judged import three_of_four

    t = pd.DataFrame({"comparison": list("abcd"), "verdict": ["holds", "holds", "holds", "fails"]})
    assert three_of_four(t).iloc[-1]["verdict"] == "holds (3 of 4 hold)"
    t["verdict"] = ["holds", "holds", "fails", "fails"]
    assert three_of_four(t).iloc[-1]["verdict"] == "fails (2 of 4 hold)"
    t["verdict"] = ["holds", "holds", "inconclusive", "fails"]
    assert three_of_four(t).iloc[-1]["verdict"] == "inconclusive (2 of 4 hold)"
    t["verdict"] = ["holds", "negligible", "negligible", "inconclusive"]  # at most 2 can still hold
    assert three_of_four(t).iloc[-1]["verdict"] == "fails (1 of 4 hold)"
    t["verdict"] = ["holds", "holds", "holds", "untestable with 7 seeds (...)"]
    assert three_of_four(t).iloc[-1]["verdict"] == "holds (3 of 4 hold)"
    t["verdict"] = ["holds", "inconclusive", "untestable at this budget (...)", "untestable at this budget (...)"]
    assert three_of_four(t).iloc[-1]["verdict"] == "untestable (2 of 4 rows cannot be judged) (1 of 4 hold)"


def test_per_task_table_uses_t_intervals_and_iqm_only_from_four_seeds():
    rows = [{"env.name": "hopper", "method.name": m, "seed": s, "generation": 0, "centre_return": float(s),
             "run_dir": f"{m}/{s}"} for m, n in (("es", 3), ("ns_ae", 5)) for s in range(n)]
    t = report.aggregate(pd.DataFrame(rows)).set_index("method")
    assert t.loc["ES", "iqm"] == "-" and t.loc["NS-AE", "iqm"] == pytest.approx(2.0)
    mean, lo, hi = stats.paired_t_ci(np.arange(5.0))
    assert (t.loc["NS-AE", "ci_low"], t.loc["NS-AE", "ci_high"]) == (lo, hi)


def test_near_the_exact_tests_floor_the_recommended_seeds_still_have_80_percent_power():
    """Hopper's NSR-AE - ES shape (effect 6.63, spread 3.82, a family of 8): the t test would say 8
    seeds, where the exact sign-flip test has about 73% power; the recommendation is checked
    against the exact test itself, and one seed fewer falls short."""
    effect, sd, alpha = 6.63, 3.82, 0.05 / 8
    z = np.array([-1.2, -0.5, 0.1, 0.6, 1.0])
    d = effect + sd * (z - z.mean()) / z.std(ddof=1)
    n, lo, hi = verdicts.power_seeds(d, np.zeros(5), True, effect, alpha)
    assert stats.t_power_n(effect, sd**2, True, alpha) < n and lo <= n <= hi

    def power(k, sims=2000):
        rng = np.random.default_rng(99)
        x = rng.normal(effect, sd, size=(sims, k))
        perm = x @ stats._signs(k).T
        obs = x.sum(axis=1, keepdims=True)
        return ((perm >= obs - 1e-12 * np.maximum(1.0, np.abs(obs))).mean(axis=1) <= alpha).mean()

    assert power(n) >= 0.75 and power(n - 1) < 0.8


def test_a_seed_with_a_nan_run_among_its_pooled_runs_is_left_out_whole():
    rows = [{"m": m, "layout": lay, "seed": s, "final": 50.0 + (m == "a"), "run_dir": f"{m}/{lay}/{s}"}
            for m in "ab" for lay in ("x", "y") for s in range(6)]
    f = pd.DataFrame(rows)
    f.loc[(f["m"] == "a") & (f["layout"] == "x") & (f["seed"] == 0), "final"] = np.nan
    f.loc[(f["m"] == "a") & (f["layout"] == "y") & (f["seed"] == 0), "final"] = 1.0  # would bias seed 0
    row = verdicts.compare(f, {"m": "a"}, {"m": "b"}, ">", "a - b", pooled=("layout",))
    assert row["seeds"] == "5 paired" and row["difference"] == 1.0
    assert row["excluded (not finite)"] == "a/x/0" and row["seeds in one arm only (left out)"] == "0"


# --- every field of a comparison's row, against an independent computation -------------------

def _all_sign_flips_p(d, alternative):
    import itertools

    d, observed = np.asarray(d, float), float(np.sum(d))
    sums = [float(np.dot(s, d)) for s in itertools.product((1, -1), repeat=len(d))]
    hits = [s >= observed - 1e-12 if alternative == "greater" else s <= observed + 1e-12 for s in sums]
    return sum(hits) / len(sums)


def _all_relabellings_p(a, b, alternative):
    import itertools

    pooled, na = np.r_[a, b], len(a)
    observed = np.mean(a) - np.mean(b)
    diffs = []
    for idx in itertools.combinations(range(len(pooled)), na):
        mask = np.zeros(len(pooled), bool)
        mask[list(idx)] = True
        diffs.append(pooled[mask].mean() - pooled[~mask].mean())
    diffs = np.array(diffs)
    hits = diffs >= observed - 1e-12 if alternative == "greater" else diffs <= observed + 1e-12
    return hits.mean()


def test_a_paired_row_holds_every_field_a_report_prints():
    from scipy import stats as sp

    a, b = np.array([3.0, 4.0, 5.0, 6.0, 7.0]), np.array([1.0, 2.0, 2.0, 5.0, 4.0])
    row = verdicts.test(verdicts.arms(_finals(a, b), {"m": "a"}, {"m": "b"}), ">")
    d = a - b
    lo, hi = sp.t.interval(0.95, len(d) - 1, loc=d.mean(), scale=sp.sem(d))
    assert set(row) == {"seeds", "runs", "n", "paired", "identical", "tied", "difference", "ci_low", "ci_high",
                        "p", "p_other", "test"}
    assert (row["seeds"], row["runs"], row["n"], row["paired"], row["identical"], row["tied"]) == (
        "5 paired", "5 vs 5", 5, True, False, 0)
    assert row["difference"] == pytest.approx(d.mean()) and (row["ci_low"], row["ci_high"]) == pytest.approx((lo, hi))
    assert row["p"] == pytest.approx(_all_sign_flips_p(d, "greater"))
    assert row["p_other"] == pytest.approx(_all_sign_flips_p(d, "less"))
    assert row["test"] == "paired sign-flip (exact)"
    other_way = verdicts.test(verdicts.arms(_finals(a, b), {"m": "a"}, {"m": "b"}), "<")
    assert (other_way["p"], other_way["p_other"]) == (row["p_other"], row["p"])


def test_an_unpaired_row_uses_welch_and_every_relabelling():
    from scipy import stats as sp

    a, b = np.array([3.0, 9.0, 5.0, 6.0, 7.0]), np.array([1.0, 2.0, 2.0, 5.0, 4.0, 0.0])
    ar = verdicts.arms(_finals(a, b, seeds_a=range(5), seeds_b=range(5, 11)), {"m": "a"}, {"m": "b"})
    row = verdicts.test(ar, ">")
    va, vb = a.var(ddof=1) / a.size, b.var(ddof=1) / b.size
    df = (va + vb) ** 2 / (va ** 2 / (a.size - 1) + vb ** 2 / (b.size - 1))
    half = sp.t.ppf(0.975, df) * np.sqrt(va + vb)
    diff = a.mean() - b.mean()
    assert (row["seeds"], row["runs"], row["n"], row["paired"], row["identical"]) == ("5 vs 6", "5 vs 6", 5,
                                                                                        False, False)
    assert row["difference"] == pytest.approx(diff)
    assert (row["ci_low"], row["ci_high"]) == pytest.approx((diff - half, diff + half))
    assert row["p"] == pytest.approx(_all_relabellings_p(a, b, "greater"))
    assert row["p_other"] == pytest.approx(_all_relabellings_p(a, b, "less"))
    assert row["test"] == "permutation (exact)"


def test_an_arm_without_runs_is_no_data_in_every_field():
    for a, b in (([1.0, 2.0], []), ([], [1.0, 2.0])):
        ar = verdicts.arms(_finals(a, b), {"m": "a"}, {"m": "b"})
        row = verdicts.test(ar, ">")
        assert row["test"] == "no data" and row["paired"] is False
        assert all(np.isnan(row[k]) for k in ("difference", "ci_low", "ci_high", "p", "p_other"))
        out = verdicts.family([row], [">"]).iloc[0]
        assert out["verdict"] == "no data" and out["seeds_needed"] == "-"


def test_a_row_without_data_still_counts_in_its_family():
    """A partial report (one task not run yet) must not decide what the complete family could not:
    5 seeds all one way give p = 1/32, which holds alone but not as one row of a family of two."""
    ar = verdicts.arms(_finals(np.arange(5.0) + 1, np.arange(5.0)), {"m": "a"}, {"m": "b"})
    seen = verdicts.test(ar, ">")
    empty = verdicts.test(verdicts.arms(_finals([1.0, 2.0], []), {"m": "a"}, {"m": "b"}), ">")
    alone = verdicts.family([seen], [">"]).iloc[0]
    assert alone["p_holm"] == pytest.approx(1 / 32) and alone["verdict"] == "holds"
    out = verdicts.family([seen, empty], [">", ">"])
    assert out["p_holm"].iloc[0] == pytest.approx(2 / 32) and out["verdict"].tolist() == ["inconclusive", "no data"]


def test_equivalence_reads_the_larger_of_the_two_shifted_p_values():
    a, b = np.array([10.0, 11.0, 9.0, 10.5, 9.5, 10.0]), np.array([10.2, 10.6, 9.4, 10.0, 9.9, 10.3])
    margin = 2.0
    row = verdicts.test(verdicts.arms(_finals(a, b), {"m": "a"}, {"m": "b"}), "=", margin)
    d = a - b
    want = max(_all_sign_flips_p(d + margin, "greater"), _all_sign_flips_p(d - margin, "less"))
    assert row["p"] == pytest.approx(want)
    assert row["p_other"] == pytest.approx(2 * min(_all_sign_flips_p(d, "greater"), _all_sign_flips_p(d, "less")))
    assert row["test"] == "TOST +-2, paired sign-flip (exact)"
    out = verdicts.family([{**row, "margin": margin}], ["="]).iloc[0]
    assert out["verdict"] == "equivalent within +-2" and out["seeds_needed"] == "-"


@pytest.mark.parametrize("expect, p, q, word", [(">", 0.01, 0.9, "holds"), (">", 0.9, 0.01, "fails"),
                                                (">", 0.2, 0.3, "inconclusive"), (">", 0.05, 0.9, "inconclusive"),
                                                ("=", 0.01, 0.9, "equivalent within +-3"),
                                                ("=", 0.9, 0.01, "different"), ("=", 0.05, 0.05, "not shown equivalent")])
def test_each_verdict_at_its_boundary(expect, p, q, word):
    row = {"test": "x", "n": 5, "seeds": "5 paired", "identical": False, "margin": 3.0}
    assert verdicts.verdict(row, p, q, expect) == word


def test_the_seeds_a_decision_needs_say_when_they_are_rough_or_against_the_claim():
    rng = np.random.default_rng(3)
    b = rng.normal(0, 1, 4)
    short = _one(_finals(b + 0.5, b + rng.normal(0, 0.5, 4)))
    assert short["verdict"].startswith("too few seeds") and short["seeds_needed"].endswith("(rough: < 5 seeds)")
    b = rng.normal(0, 1, 6)
    a = b - 0.3 + rng.normal(0, 0.5, 6)
    against = _one(_finals(a, b))
    assert against["difference"] < 0 and against["seeds_needed"].endswith("(to show the opposite of the claim)")
    n, lo, hi = verdicts.power_seeds(a, b, True, against["difference"], 0.05)
    assert against["seeds_needed"] == f"{n} [{lo}-{hi or '>1000'}] (to show the opposite of the claim)"
    one = _one(_finals([1.0], [0.0]))
    assert one["seeds_needed"].startswith("unknown")


def test_a_family_adds_both_directions_holm_adjusted_and_keeps_the_rows_fields():
    rows = [{"test": "x", "n": 5, "seeds": "5 paired", "identical": False, "difference": 1.0, "p": p, "p_other": q,
             "label": i} for i, (p, q) in enumerate([(0.01, 0.9), (0.04, 0.02), (0.03, 0.6)])]
    out = verdicts.family(rows, [">", ">", ">"])
    np.testing.assert_allclose(out["p_holm"], verdicts.holm([0.01, 0.04, 0.03]))
    np.testing.assert_allclose(out["p_holm_other_way"], verdicts.holm([0.9, 0.02, 0.6]))
    assert list(out["verdict"]) == ["holds", "inconclusive", "inconclusive"]  # 0.02 * 3 = 0.06: not "fails"
    assert list(out["label"]) == [0, 1, 2] and "_power" not in out
    assert list(out["seeds_needed"]) == ["> 1000"] * 3  # no power computed: no n reaches 80%


def _nct_n(effect, var, paired, alpha, power=0.8):
    """Seeds per arm for a one-sided t test to reach `power` (noncentral t), by hand."""
    from scipy import stats as sp

    for n in range(2, 100_000):
        df = n - 1 if paired else 2 * n - 2
        se = np.sqrt(var / n) if paired else np.sqrt(2 * var / n)
        if sp.nct.sf(sp.t.ppf(1 - alpha, df), df, abs(effect) / se) >= power:
            return n


@pytest.mark.parametrize("paired", [True, False])
def test_beyond_the_exact_range_the_seeds_needed_are_the_t_tests_with_a_chi_square_range(paired):
    """A small effect against a large spread needs more than EXACT_FLIPS seeds, where the t test's
    n stands; the range is that n at the ends of the variance's 95% chi-square interval."""
    from scipy import stats as sp

    rng = np.random.default_rng(4)
    a, b = rng.normal(0.3, 1.0, 8), rng.normal(0.0, 1.3, 8)
    effect, alpha = 0.3, 0.05 / 3
    if paired:
        var, df = (a - b).var(ddof=1), a.size - 1
    else:
        var, df = (a.var(ddof=1) + b.var(ddof=1)) / 2, a.size + b.size - 2
    want = [_nct_n(effect, v, paired, alpha) for v in (var, var * df / sp.chi2.ppf(0.975, df),
                                                        var * df / sp.chi2.ppf(0.025, df))]
    assert min(want) > stats.EXACT_FLIPS and want[1] < want[0] < 1000
    want = tuple(None if k > 1000 else k for k in want)  # beyond 1000 seeds: None, printed "> 1000"
    assert verdicts.power_seeds(a, b, paired, effect, alpha) == tuple(want)
    assert verdicts.power_seeds(a, b, paired, -effect, alpha) == tuple(want)  # the size of the effect, either sign
    assert verdicts.power_seeds(list(a), list(b), paired, effect, alpha) == tuple(want)
    capped = verdicts.power_seeds(a, b, paired, effect, alpha, most=want[0])  # beyond `most`: None
    assert capped[0] == want[0] and capped[1] == want[1] and capped[2] is None


def test_the_seeds_needed_are_unknown_without_an_effect_or_two_seeds_and_the_floor_without_spread():
    a, b = np.array([1.0, 2.0, 3.0]), np.array([0.0, 1.0, 2.5])
    for effect in (0.0, np.nan, np.inf):
        assert verdicts.power_seeds(a, b, True, effect, 0.05) == (None, None, None)
    assert verdicts.power_seeds(a[:1], b[:1], True, 1.0, 0.05) == (None, None, None)
    assert verdicts.power_seeds(a[:2], b[:2], True, 1.0, 0.05)[0] is not None  # two seeds: an estimate
    floor = stats.permutation_floor(0.05, True)
    assert verdicts.power_seeds(a + 1, a, True, 1.0, 0.05) == (floor, floor, floor)  # constant difference
    floor = stats.permutation_floor(0.05, False)
    assert verdicts.power_seeds(np.ones(3) * 2, np.ones(3), False, 1.0, 0.05) == (floor, floor, floor)
    one = np.array([5.0, 5.0, 5.0])
    assert verdicts.power_seeds(one + np.array([0.0, 1.0, 0.0]), one, True, 0.3, 0.05)[0] > floor


def test_for_two_independent_arms_the_recommended_seeds_have_the_exact_tests_power():
    """Within the exact range: the relabelling test itself, simulated apart (another seed, more
    draws), has about 80% power at the n recommended and less one seed below."""
    effect, sd, alpha = 2.0, 1.5, 0.05
    z = np.array([-1.2, -0.5, 0.1, 0.6, 1.0])
    a, b = effect + sd * (z - z.mean()) / z.std(ddof=1), sd * (z[::-1] - z.mean()) / z.std(ddof=1)
    n, lo, hi = verdicts.power_seeds(a, b, False, effect, alpha)
    assert n <= stats.EXACT_FLIPS and lo <= n <= hi

    def power(k, sims=600):
        rng = np.random.default_rng(123)
        return np.mean([stats.permutation_p(rng.normal(effect, sd, k), rng.normal(0.0, sd, k), "greater",
                                            n_resamples=1000) <= alpha for _ in range(sims)])

    assert power(n) >= 0.74 and power(n - 1) < 0.8


def test_the_exact_power_search_starts_where_told_and_stops_at_most():
    assert verdicts.exact_power_n(2.0, 1.0, True, 0.05, 0.8, start=20, most=19) is None
    assert verdicts.exact_power_n(2.0, 1.0, True, 0.05, 0.8, start=19, most=19) == 19  # past the exact range
    assert verdicts.exact_power_n(50.0, 1.0, True, 0.05, 0.8, start=5, most=5) == 5  # the floor, at once
    assert verdicts.exact_power_n(50.0, 1.0, True, 0.05, 0.8, start=4, most=10) == 5  # 4 seeds cannot reach 5%
    assert verdicts.exact_power_n(50.0, 1.0, False, 0.05, 0.8, start=2, most=10) == 3  # 1/C(6, 3) = 5%
    # beyond C(16, 8) relabellings each simulated test samples them (500 per test): 9 seeds per arm
    assert verdicts.exact_power_n(50.0, 1.0, False, 0.05, 0.8, start=9, most=9) == 9


def test_holm_counts_a_missing_p_in_the_family_and_caps_at_one():
    # a row without data (a partial report) still counts: the family of 3 is what was declared
    np.testing.assert_allclose(verdicts.holm([0.01, None, 0.02]), [0.03, np.nan, 0.04])
    np.testing.assert_allclose(verdicts.holm([0.6, 0.7]), [1.0, 1.0])
    np.testing.assert_allclose(verdicts.holm([0.3, 0.3, 0.01]), [0.6, 0.6, 0.03])  # ties: one value


@pytest.mark.parametrize("expect, p, q, word", [(">", 0.9, 0.05, "inconclusive"), ("<", 0.049, 0.9, "holds")])
def test_a_verdict_needs_p_strictly_below_alpha(expect, p, q, word):
    row = {"test": "x", "n": 5, "seeds": "5 paired", "identical": False}
    assert verdicts.verdict(row, p, q, expect) == word


def test_seeds_needed_says_how_many_seeds_have_not_diverged():
    """NSR is ES until w first leaves 1, so at a short budget most of its seeds equal ES's: those
    zeros shrink the spread with the effect, and a power estimate from them says the seeds not."""
    es = [10.0, 20.0, 30.0, 40.0, 50.0]
    one = _one(_finals([10.0, 20.0, 30.0, 40.0, 45.0], es))  # one seed diverged: no spread to read
    assert one["seeds_needed"] == "unknown (4 of 5 seeds identical: not diverged)"
    assert one["verdict"] == "inconclusive"
    two = _one(_finals([10.0, 20.0, 30.0, 41.0, 45.0], es))
    assert two["seeds_needed"].endswith(" (3 of 5 seeds identical: not diverged)")
    assert two["seeds_needed"][0].isdigit()
    assert "not diverged" not in _one(_finals([11.0, 22.0, 33.0, 44.0, 55.0], es))["seeds_needed"]
    assert "tied" not in one.index  # the report's columns are unchanged


def test_what_a_comparison_row_names_and_the_seeds_needed_in_each_case():
    x = [10.0, 20.0, 30.0, 40.0, 50.0]
    assert _one(_finals(x, x))["seeds_needed"] == "-"  # identical arms: nothing to decide
    finals = _finals([1.0, np.nan, 3.0, 4.0, 5.0, 6.0], [0.0, 1.0, np.nan, 2.0, 3.0], seeds_b=[0, 1, 2, 3, 7])
    row = verdicts.compare(finals, {"m": "a"}, {"m": "b"}, ">", "a - b")
    assert row["comparison"] == "a - b"
    assert row["excluded (not finite)"] == "a/1; b/2"
    assert row["seeds in one arm only (left out)"] == "1, 2, 4, 5, 7"  # a seed left out of one arm is unshared
    assert "_power" not in verdicts.compare(finals, {"m": "a"}, {"m": "b"}, "=", "a = b", margin=1.0)
    # against the claim and fewer than five seeds: both said
    short = _one(_finals([1.0, 2.0, 2.5, 3.0], [2.0, 2.5, 3.5, 3.5]))
    assert short["seeds_needed"].endswith("(rough: < 5 seeds) (to show the opposite of the claim)")
    # two seeds: an estimate, however rough
    assert _one(_finals([3.0, 5.0], [1.0, 2.0]))["seeds_needed"].split()[0].isdigit()
    # no difference at all: nothing to show either way
    level = _one(_finals([1.0, 3.0, 2.0, 2.0, 2.0], [2.0, 2.0, 2.0, 1.0, 3.0], seeds_b=range(5, 10)), expect="<")
    assert level["difference"] == 0 and "opposite" not in level["seeds_needed"]
    # the family's size divides alpha, and an upper end beyond 1000 seeds is printed so
    rng = np.random.default_rng(4)
    a, b = rng.normal(0.6, 1.0, 8), rng.normal(0.0, 1.3, 8)  # a difference of 0.19 over a spread of 1.6
    row = verdicts.compare(_finals(a, b), {"m": "a"}, {"m": "b"}, ">", "a - b", family_size=3)
    n, lo, hi = verdicts.power_seeds(a, b, True, row["difference"], 0.05 / 3)
    assert hi is None and verdicts.family([row], [">"]).iloc[0]["seeds_needed"] == f"{n} [{lo}->1000]"


def test_many_seeds_are_tested_by_sampled_permutations_and_named_so():
    rng = np.random.default_rng(6)
    a, b = rng.normal(1.0, 1.0, 17), rng.normal(0.0, 1.0, 17)
    assert verdicts.test(verdicts.arms(_finals(a, b), {"m": "a"}, {"m": "b"}), ">")["test"] == \
        "paired sign-flip (sampled)"
    assert verdicts.test(verdicts.arms(_finals(a[:16], b[:16]), {"m": "a"}, {"m": "b"}), ">")["test"] == \
        "paired sign-flip (exact)"  # 16 seeds: all 65,536 flips
    far = verdicts.arms(_finals(a[:9], b[:9], seeds_a=range(9), seeds_b=range(9, 18)), {"m": "a"}, {"m": "b"})
    assert verdicts.test(far, ">")["test"] == "permutation (sampled)"  # C(18, 9) = 48,620 > 20,000
    near = verdicts.arms(_finals(a[:8], b[:8], seeds_a=range(8), seeds_b=range(8, 16)), {"m": "a"}, {"m": "b"})
    assert verdicts.test(near, ">")["test"] == "permutation (exact)"  # C(16, 8) = 12,870


def test_equivalence_of_two_independent_arms_shifts_one_arm_by_the_margin():
    a, b = np.array([10.0, 11.0, 9.0, 10.5, 9.5]), np.array([10.2, 10.6, 9.4, 10.0, 9.9])
    ar = verdicts.arms(_finals(a, b, seeds_a=range(5), seeds_b=range(5, 10)), {"m": "a"}, {"m": "b"})
    row = verdicts.test(ar, "=", 2.0)
    want = max(_all_relabellings_p(a + 2.0, b, "greater"), _all_relabellings_p(a - 2.0, b, "less"))
    assert row["p"] == pytest.approx(want) and row["test"] == "TOST +-2, permutation (exact)"


@pytest.mark.parametrize("expect", [">", "<"])
def test_a_difference_of_zero_is_against_neither_claim(expect):
    level = _one(_finals([1.0, 3.0, 2.0, 2.0, 2.0], [2.0, 2.0, 2.0, 1.0, 3.0], seeds_b=range(5, 10)), expect=expect)
    assert level["difference"] == 0 and "opposite" not in level["seeds_needed"]


def test_an_arm_is_every_condition_at_once_and_two_runs_of_a_cell_are_named():
    rows = [{"m": m, "x": x, "seed": s, "final": 100.0 * (m == "a") + 10.0 * x + s, "run_dir": f"{m}/{x}/{s}"}
            for m in "ab" for x in (0, 1) for s in range(5)]
    f = pd.DataFrame(rows)
    xa, runs, bad = verdicts.per_seed(f, {"m": "a", "x": 1})
    assert runs == 5 and xa.tolist() == [110.0, 111.0, 112.0, 113.0, 114.0] and bad == []
    twice = pd.concat([f, f[(f["m"] == "a") & (f["x"] == 1) & (f["seed"] == 2)].assign(run_dir="again/1"),
                       f[(f["m"] == "a") & (f["x"] == 1) & (f["seed"] == 2)].assign(run_dir="again/2")])
    with pytest.raises(ValueError, match=r"^two runs of one seed and configuration \(a/1/2, again/1\): remove one "
                                         r"\(or pack them apart\)$"):
        verdicts.per_seed(twice, {"m": "a", "x": 1})


def test_arms_without_a_shared_seed_leave_none_out():
    ar = verdicts.arms(_finals([1.0, 2.0], [3.0, 4.0], seeds_a=[0, 1], seeds_b=[2, 3]), {"m": "a"}, {"m": "b"})
    assert ar.unshared == [] and not ar.paired and len(ar.a) == len(ar.b) == 2


def test_claim_families_holm_within_each_family_in_the_order_given():
    """Walker2d's and the tuned comparison's tables: one-sided a > b per row, Holm within a family
    only, rows named by label(a, b), families in their first-mentioned order."""
    base = np.arange(5.0) * 100
    level = {"x": base + 1, "y": base, "z": base + 2, "w": base - 3}
    finals = pd.DataFrame([{"method.name": m, "seed": s, "final": v, "run_dir": f"{m}/{s}"}
                           for m, vals in level.items() for s, v in enumerate(vals)])
    t = verdicts.claim_families(finals, [("2", "z", "y"), ("1", "x", "y"), ("2", "w", "y")], lambda a, b: f"{a}>{b}")
    assert t["claim"].tolist() == ["2", "2", "1"] and t["comparison"].tolist() == ["z>y", "w>y", "x>y"]
    assert "p_other_way" in t and "p_other" not in t
    assert t["p"].tolist() == [1 / 32, 1.0, 1 / 32]
    assert np.allclose(t["p_holm"], [2 / 32, 1.0, 1 / 32])  # a family of two, and a family of one
    assert np.allclose(t["p_holm_other_way"], [1.0, 2 / 32, 1.0])
    assert t["verdict"].tolist() == ["inconclusive", "inconclusive", "holds"]
    assert list(t.index) == [0, 1, 2]
    assert [("opposite" in n) for n in t["seeds_needed"]] == [False, True, False]  # w is below y: against a > b
    pair = [verdicts.compare(finals, {"method.name": a}, {"method.name": "y"}, ">", f"{a}>y", family_size=2)
            for a in ("z", "w")]  # the seeds a family of two needs, as the report's families count them
    assert t["seeds_needed"].tolist()[:2] == verdicts.family(pair, [">", ">"])["seeds_needed"].tolist()


@pytest.mark.parametrize("expect, shift", [("<", 0.5), (">", -0.5)])
def test_a_difference_against_the_claim_says_so_however_small(expect, shift):
    b = np.array([1.0, 4.0, 2.0, 8.0, 5.0, 3.0])
    row = _one(_finals(b + shift + np.array([0.1, -0.1, 0.05, -0.05, 0.0, 0.0]), b), expect=expect)
    assert row["difference"] == pytest.approx(shift) and row["seeds_needed"].endswith("(to show the opposite of the claim)")


@pytest.mark.parametrize("shift", [-1.5, 1.5])
def test_unpaired_equivalence_reads_the_binding_side_whichever_it_is(shift):
    """a below b makes the lower shifted test bind, a above b the upper: p is the larger either way."""
    b = np.array([10.2, 10.6, 9.4, 10.0, 9.9])
    a = b + shift + np.array([0.2, -0.3, 0.1, 0.0, -0.1])
    ar = verdicts.arms(_finals(a, b, seeds_a=range(5), seeds_b=range(5, 10)), {"m": "a"}, {"m": "b"})
    low, high = _all_relabellings_p(a + 2.0, b, "greater"), _all_relabellings_p(a - 2.0, b, "less")
    assert (low > high) == (shift < 0)
    assert verdicts.test(ar, "=", 2.0)["p"] == pytest.approx(max(low, high))


def test_paired_equivalence_reads_the_binding_side_whichever_it_is():
    b = np.array([10.2, 10.6, 9.4, 10.0, 9.9, 10.1])
    for shift in (-1.5, 1.5):
        a = b + shift + np.array([0.8, -0.9, 0.6, -0.7, 0.9, -0.4])  # one shifted side off the exact floor
        d = a - b
        low, high = _all_sign_flips_p(d + 2.0, "greater"), _all_sign_flips_p(d - 2.0, "less")
        assert (low > high) == (shift < 0)
        assert verdicts.test(verdicts.arms(_finals(a, b), {"m": "a"}, {"m": "b"}), "=", 2.0)["p"] == pytest.approx(max(low, high))


def test_power_seeds_has_no_answer_without_an_effect_or_a_spread_to_read():
    none = (None, None, None)
    assert verdicts.power_seeds([1.0], [0.0], True, 1.0, 0.05) == none  # one seed: no spread
    assert verdicts.power_seeds([1.0, 2.0], [0.0], False, 1.0, 0.05) == none
    assert verdicts.power_seeds([1.0, 2.0], [0.0, 0.5], True, np.nan, 0.05) == none
    assert verdicts.power_seeds([1.0, 2.0], [0.0, 0.5], True, 0.0, 0.05) == none
    floor = stats.permutation_floor(0.05, True)
    assert verdicts.power_seeds([1.0, 2.0, 3.0], [0.0, 1.0, 2.0], True, 1.0, 0.05) == (floor, floor, floor)  # no spread
    for effect in (0.0, np.nan, np.inf):  # no effect to power, with no spread either
        assert verdicts.power_seeds([1.0, 2.0, 3.0], [1.0, 2.0, 3.0], True, effect, 0.05) == none
        assert verdicts.power_seeds([1.0, 2.0, 3.0], [0.0, 1.0, 2.0], True, effect, 0.05) == none
    b = np.array([5.0, 1.0, 3.0])
    n, lo, hi = verdicts.power_seeds(b + np.array([0.0, 1.0, 2.0]), b, True, 1.0, 0.05)  # differences of variance 1
    assert n > floor and lo <= n <= (hi or 10**9)
    assert verdicts.power_seeds(b + np.array([0.0, 1.0, 2.0]), b, True, 0.05, 0.05, most=40) == (None, None, None)
    # the t test says 8 seeds, the exact test needs 9: past most=8, so no answer
    assert verdicts.exact_power_n(1.0, 1.0, True, 0.05, 0.8, 8, 8) == 9
    assert verdicts.power_seeds(b + np.array([0.0, 1.0, 2.0]), b, True, 1.0, 0.05, most=8)[0] is None


def test_exact_power_n_is_the_first_n_whose_seeded_sign_flip_tests_reach_the_power():
    """By hand: at each n from start, 300 seeded normal samples of n differences, each judged by
    every sign flip; the first n where 80% reach p <= alpha."""
    import itertools

    def by_hand(effect, var, start):
        for n in range(start, 17):
            d = np.random.default_rng(n).normal(effect, np.sqrt(var), size=(300, n))
            flips = np.array(list(itertools.product((1.0, -1.0), repeat=n)))
            p = np.array([np.mean(flips @ row >= row.sum() - 1e-12 * max(1.0, abs(row.sum()))) for row in d])
            if np.mean(p <= 0.05) >= 0.8:
                return n
        return 17

    for effect, var in ((1.0, 1.0), (2.0, 1.0)):
        assert verdicts.exact_power_n(effect, var, True, 0.05, 0.8, 5, 100) == by_hand(effect, var, 5)
    assert verdicts.exact_power_n(0.05, 1.0, True, 0.05, 0.8, 16, 100) == 17  # not by 16: past the exact tests
    assert verdicts.exact_power_n(1.0, 1.0, True, 0.05, 0.8, 9, 8) is None
