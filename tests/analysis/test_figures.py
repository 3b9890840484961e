"""Figures on synthetic results with known values (the make targets: integration/test_make_figures.py)."""

import numpy as np
import pandas as pd
import pytest

from nsbench.analysis import fig1, fig2, fig3, fig5


def synthetic_curves(tasks=("hopper", "half_cheetah"), methods=("ns_knn", "ns_ae"), seeds=3, gens=20):
    rows = []
    for t in tasks:
        for mi, m in enumerate(methods):
            for s in range(seeds):
                for g in range(gens):
                    rows.append({"env.name": t, "method.name": m, "seed": s, "generation": g,
                                 "centre_return": 10.0 * mi + s + 0.0 * g, "run_dir": f"/r/{t}/{m}/{s}"})
    return pd.DataFrame(rows)


def test_fig1_one_panel_per_task_one_line_per_method_with_known_values():
    fig, table = fig1.make(synthetic_curves())
    axes = [a for a in fig.axes if a.get_visible()]
    assert [a.get_title() for a in axes] == ["HalfCheetah", "Hopper"]
    for ax in axes:
        lines = ax.get_lines()
        assert [ln.get_label().split(" (")[0] for ln in lines] == ["NS-KNN", "NS-AE"]
        # seeds 0, 1, 2 -> mean 1 for NS-KNN, 11 for NS-AE, flat over generations
        np.testing.assert_allclose(lines[0].get_ydata(), 1.0)
        np.testing.assert_allclose(lines[1].get_ydata(), 11.0)
    assert set(table["method"]) == {"ns_knn", "ns_ae"} and (table["n_seeds"] == 3).all()


def test_fig2_overlays_the_authors_runs_labelled():
    from nsbench.analysis.data import reference_curves

    df = synthetic_curves(tasks=("hopper",), methods=("es", "nsr_knn", "nsr_ae"))
    fig, table = fig2.make(df, reference=reference_curves())
    labels = [ln.get_label() for ln in fig.axes[0].get_lines()]
    assert sum("authors' runs, gym v2" in lab for lab in labels) == 3
    assert set(table["source"]) == {"nsbench", "authors (gym v2)"}
    assert table[table.source == "authors (gym v2)"]["generation"].max() <= 19


def test_fig3_boxes_and_points_match_the_table():
    rows = []
    for sp in (0.25, 0.5, 1.0):
        for h in ("100", "100,50"):
            for s in range(4):
                for g in range(10):
                    rows.append({"env.name": "hopper", "method.name": "ns_ae", "novelty.sparsity": sp,
                                 "novelty.hidden": h, "seed": s, "generation": g,
                                 "centre_return": 100 * sp + s, "run_dir": f"/r/{sp}/{h}/{s}"})
    fig, table = fig3.make(pd.DataFrame(rows))
    ax = fig.axes[0]
    assert len(table) == 6 and (table["n_seeds"] == 4).all()
    points = np.concatenate([c.get_offsets()[:, 1] for c in ax.collections])
    assert len(points) == 24
    np.testing.assert_allclose(sorted(points), sorted([100 * sp + s for sp in (0.25, 0.5, 1.0) for _ in "ab"
                                                       for s in range(4)]))
    assert table.set_index(["x_value", "novelty.hidden"]).loc[(0.5, "100"), "median"] == pytest.approx(51.5)


def test_fig5_tells_the_two_ablations_apart_by_the_sweep_that_ran_them():
    rows = []
    for sweep, key, values in (("seq_length", "behavior.length", (50, 100)), ("archive_size", "novelty.archive_size",
                                                                               (200, 1000))):
        for v in values:
            for kind in ("knn", "ae"):
                for seed in range(2):
                    run = {"env.name": "hopper", "method.name": f"ns_{kind}", "behavior.length": 50,
                           "novelty.archive_size": 1000, "novelty.kind": kind, "seed": seed, "sweep": sweep, key: v,
                           "run_dir": f"/r/{sweep}/{kind}/{v}/{seed}"}
                    rows += [{**run, "generation": g, "centre_return": float(v + seed)} for g in range(10)]
    fig, table = fig5.make(pd.DataFrame(rows))
    by_panel = table.groupby("panel")["x_value"].apply(lambda x: sorted(set(x))).to_dict()
    assert by_panel == {"(a) sequence length, kNN": [50, 100], "(b) sequence length, AE": [50, 100],
                        "(c) archive size, kNN": [200, 1000], "(d) buffer size, AE": [200, 1000]}
    assert (table["n_seeds"] == 2).all()


def test_validation_figure_puts_both_variants_beside_the_authors_logs():
    from nsbench.analysis import validate

    rows = []
    for variant, level in (("paper", 10.0), ("authors", 30.0)):
        for seed in range(2):
            rows += [{"env.name": "inverted_pendulum", "method.name": "es", "variant.name": variant, "seed": seed,
                      "generation": g, "centre_return": level + seed, "run_dir": f"/r/{variant}/{seed}"}
                     for g in range(120)]
    logs = pd.DataFrame([{"env": "inverted_pendulum", "method": "es", "run_dir": f"a{r}", "iteration": i,
                          "ret": 50.0 + r} for r in range(3) for i in range(0, 301, 10)])
    fig, table = validate.make(pd.DataFrame(rows), reference=logs)
    at100 = table[table["iteration"] == 100].set_index("source")
    assert at100.loc["paper", "mean"] == pytest.approx(10.5) and at100.loc["authors", "mean"] == pytest.approx(30.5)
    assert (at100.loc["logs", "min"], at100.loc["logs", "max"], at100.loc["logs", "n_runs"]) == (50.0, 52.0, 3)
    # each nsbench row says whether its mean is inside the logged runs' range: 10.5 and 30.5 are not
    assert (at100.loc["paper", "in_logs_range"], at100.loc["authors", "in_logs_range"]) == ("no", "no")
    assert at100.loc["logs", "in_logs_range"] == ""
    # the runs behind each row, and a rank test against the logged runs: 2 runs below all 3 of
    # theirs is the most extreme of C(5, 2) = 10 orderings, two-sided p = 2/10
    assert at100.loc["authors", "runs"] == "30.0;31.0" and at100.loc["logs", "runs"] == "50.0;51.0;52.0"
    assert at100.loc["authors", "ratio_to_logs"] == pytest.approx(30.5 / 51.0, abs=1e-3)
    assert at100.loc["authors", "mw_p"] == pytest.approx(0.2) and np.isnan(at100.loc["logs", "mw_p"])
    inside = validate.inside_logs_range(pd.DataFrame([
        {"env": "t", "method": "es", "iteration": 1, "source": s, "mean": m, "min": lo, "max": hi}
        for s, m, lo, hi in (("logs", 5.0, 4.0, 6.0), ("paper", 4.0, 0.0, 9.0), ("authors", 6.5, 6.0, 7.0))]))
    assert inside["in_logs_range"].tolist() == ["", "yes", "no"]  # the range's ends count as inside
    labels = [ln.get_label() for ln in fig.axes[0].get_lines()]
    assert any("variant=paper" in s for s in labels) and any("variant=authors" in s for s in labels)


def test_a_generation_lines_up_with_the_authors_iteration_by_its_updates():
    """Their iteration k: the mean of the returns after updates k-49..k. A synthetic curve whose
    return is the number of updates its centre has had: every variant's trailing mean at iteration
    k is then k - 24.5 (once k >= 49), whichever centre order the run used."""
    from nsbench.analysis import validate
    from nsbench.core.final import trailing_mean, updates_done

    assert updates_done(0, "with_population") == 0 and updates_done(0, "after_update") == 1
    rows = []
    for order, variant in (("with_population", "paper"), ("after_update", "authors")):
        rows += [{"env.name": "hopper", "method.name": "es", "variant.name": variant, "es.centre_eval": order,
                  "seed": 0, "generation": g, "centre_return": float(updates_done(g, order)),
                  "run_dir": f"/r/{order}"} for g in range(251)]
    m = pd.DataFrame(rows)
    assert (validate.iterations(m) == m["centre_return"]).all()
    logs = pd.DataFrame([{"env": "hopper", "method": "es", "run_dir": "a", "iteration": k,
                          "ret": trailing_mean(np.arange(1.0, 251))[k - 1]} for k in (100, 250)])
    _, table = validate.make(m, reference=logs)
    for source in ("paper", "authors"):
        row = table[(table["source"] == source) & (table["iteration"] == 250)].iloc[0]
        assert row["mean"] == pytest.approx(250 - 24.5)
    assert table.loc[table["source"] == "logs", "mean"].tolist() == pytest.approx([100 - 24.5, 250 - 24.5])


def test_aggregate_figure_normalises_by_random_and_the_authors_es():
    from nsbench.analysis import fig_aggregate

    rows = []
    for task, es_final in (("hopper", 1273.3), ("half_cheetah", 2197.0)):
        for method, final in (("es", es_final), ("nsr_ae", es_final / 2)):
            for seed in range(3):
                rows += [{"env.name": task, "method.name": method, "seed": seed, "generation": g,
                          "centre_return": 0.0 if g == 0 else final, "run_dir": f"/r/{task}/{method}/{seed}"}
                         for g in range(20)]
    fig, table = fig_aggregate.make(pd.DataFrame(rows))
    iqm = table[table["statistic"] == "IQM"].set_index("method")["estimate"]
    # random (generation 0) = 0, the authors' ES = 1: ES lands at 1, half of it at 0.5
    assert iqm["ES"] == pytest.approx(1.0, abs=0.01) and iqm["NSR-AE"] == pytest.approx(0.5, abs=0.01)
    _, pairs, _ = fig_aggregate.tables(pd.DataFrame(rows))
    assert pairs.set_index("comparison").loc["P(NSR-AE > ES)", "estimate"] == 0.0


def test_identical_runs_bands_show_the_top_methods_colour_not_a_mix():
    """NSR is ES until its w leaves 1: three identical bands. Translucent fills stacked them into a
    brown no method has; a pixel inside the band must be the tint of one method's colour."""
    from nsbench.analysis.data import METHOD_COLOR
    from nsbench.analysis.plots import tint

    df = synthetic_curves(tasks=("hopper",), methods=("es", "nsr_knn", "nsr_ae"))
    df["centre_return"] = df["seed"] * 10.0 + df["generation"]  # the same runs for every method: a wide band
    fig, _ = fig2.make(df)
    ax = fig.axes[0]
    fig.canvas.draw()
    rgba = np.asarray(fig.canvas.buffer_rgba())[..., :3] / 255.0
    gen, value = 10, 10 + 3.0  # inside the band (mean 20, seeds 0-20), away from the mean line and the edges
    x, y = ax.transData.transform((gen, value))
    pixel = rgba[int(round(fig.canvas.get_width_height()[1] - y)), int(round(x))]
    tints = {m: tint(c) for m, c in METHOD_COLOR.items()}
    assert min(np.abs(pixel - t).max() for t in tints.values()) < 0.02, f"band pixel {pixel} is no method's tint"
    assert all(c.get_alpha() in (None, 1.0) for c in ax.collections), "a translucent band mixes with the others"
