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
    np.testing.assert_allclose(verdicts.holm([0.5, np.nan, 0.001]), [0.5, np.nan, 0.002])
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
    t = pd.DataFrame({"comparison": list("abcd"), "verdict": ["holds", "holds", "holds", "fails"]})
    assert report._three_of_four(t).iloc[-1]["verdict"] == "holds (3 of 4 hold)"
    t["verdict"] = ["holds", "holds", "fails", "fails"]
    assert report._three_of_four(t).iloc[-1]["verdict"] == "fails (2 of 4 hold)"
    t["verdict"] = ["holds", "holds", "inconclusive", "fails"]
    assert report._three_of_four(t).iloc[-1]["verdict"] == "inconclusive (2 of 4 hold)"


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
        return ((perm >= x.sum(axis=1, keepdims=True) - 1e-12).mean(axis=1) <= alpha).mean()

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
