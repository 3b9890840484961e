"""The validation figure on synthetic results beside the authors' logs, generation against iteration."""

import numpy as np
import pandas as pd
import pytest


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
