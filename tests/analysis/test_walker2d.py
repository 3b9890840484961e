"""Walker2d, the task the paper did not show: claims 1-2 on the authors' runs and on nsbench's,
kept apart from the paper's four tasks."""

import numpy as np
import pandas as pd
import pytest
from nsbench.analysis import report, walker2d


def _authors(levels: dict) -> pd.DataFrame:
    """5 runs per configuration of each method at the given configuration means (+-1, +-2)."""
    rows = []
    for method, means in levels.items():
        for c, mean in enumerate(means):
            rows += [{"env": "walker2d", "method": method, "configuration": f"{method}{c}",
                      "run_dir": f"{method}/{c}/{r}", "iteration": 2000, "final": mean + d}
                     for r, d in enumerate((-2.0, -1.0, 0.0, 1.0, 2.0))]
    return pd.DataFrame(rows)


def test_the_best_and_the_upper_median_configuration_are_chosen_by_mean():
    f = _authors({"ns_ae": [10.0, 40.0, 30.0, 20.0], "ns_knn": [5.0], "nsr_knn": [7.0, 9.0]})
    assert walker2d.chosen(f, "ns_ae", "best")["configuration"].unique().tolist() == ["ns_ae1"]
    assert walker2d.chosen(f, "ns_ae", "median")["configuration"].unique().tolist() == ["ns_ae2"]  # 2nd of 4
    assert walker2d.chosen(f, "ns_knn", "median")["configuration"].unique().tolist() == ["ns_knn0"]
    assert walker2d.chosen(f, "nsr_knn", "median")["configuration"].unique().tolist() == ["nsr_knn1"]  # the best


def test_the_authors_unseeded_runs_are_compared_as_independent_samples_per_family():
    f = _authors({"es": [100.0], "ns_knn": [100.0], "ns_ae": [0.0, 50.0, 200.0], "nsr_knn": [100.0],
                  "nsr_ae": [100.0, 300.0]})
    t = walker2d.authors_table(f).set_index(["configuration", "comparison"])
    best = t.loc[("best", "NS-AE - NS-KNN")]
    assert best["seeds"] == "5 vs 5" and best["test"] == "permutation (exact)" and best["configurations"] == "3 vs 1"
    assert best["p"] == pytest.approx(1 / 252) and best["verdict"] == "holds"  # every AE run above every kNN run
    assert t.loc[("median", "NS-AE - NS-KNN")]["verdict"] == "fails"  # the median AE configuration: 50 < 100
    # claim 2a is a family of two: Holm doubles the smaller p
    two = t.loc[[("best", "NSR-KNN - ES"), ("best", "NSR-AE - ES")]]
    assert two["p_holm"].min() == pytest.approx(2 * two["p"].min())
    assert list(t.index.get_level_values(0)) == ["best"] * 4 + ["median"] * 4


def test_the_authors_walker2d_extract_holds_every_run_of_their_grid():
    f = walker2d.authors_finals()
    per = f.groupby("method")["configuration"].nunique().to_dict()
    assert per == {"es": 1, "ns_knn": 1, "nsr_knn": 2, "ns_ae": 9, "nsr_ae": 18} and len(f) == 200
    sizes = f.groupby(["method", "configuration"]).size()
    assert set(sizes) == {5, 10} and (sizes == 10).sum() == 9 and (f["iteration"] == 2000).all()
    # a setting of 10 runs was filed in two folders (analysis/reference/extract.py: NOT_SETTINGS)
    twice = sizes[sizes == 10].index[0]
    dirs = f[(f["method"] == twice[0]) & (f["configuration"] == twice[1])]["run_dir"]
    assert dirs.str.rsplit("/", n=2).str[0].nunique() == 2
    configs = pd.read_csv(walker2d.REFERENCE / "configurations.csv").set_index(["env", "method"])
    best = f.groupby(["method", "configuration"])["final"].mean().groupby("method").max()
    for m, v in best.items():  # the same numbers as the selection-bias table's
        assert v == pytest.approx(configs.loc[("walker2d", m), "best_final_mean"], abs=0.06)


def _runs(task, levels: dict, seeds=range(5)) -> list[dict]:
    return [{"env.name": task, "method.name": m, "seed": s, "generation": g, "centre_return": v + s,
             "run_dir": f"/r/{task}/{m}/{s}"} for m, v in levels.items() for s in seeds for g in range(10)]


def test_the_paper_claims_leave_walker2d_out_and_its_own_section_pairs_nsbench_runs_by_seed():
    levels = {"es": 10.0, "ns_knn": 10.0, "ns_ae": 20.0, "nsr_knn": 10.0, "nsr_ae": 20.0}
    methods = pd.DataFrame(_runs("hopper", levels) + _runs("walker2d", levels))
    empty = pd.DataFrame()
    tables = dict(report.claims(methods, empty, empty, empty))
    for text, table in tables.items():
        if table is not None:
            assert not table["comparison"].str.contains("walker2d|Walker2d").any(), text
    ours = walker2d.nsbench_table(methods)
    row = ours.set_index("comparison").loc["NS-AE - NS-KNN"]
    assert row["seeds"] == "5 paired" and row["difference"] == pytest.approx(10.0) and row["verdict"] == "holds"
    assert walker2d.nsbench_table(methods[methods["env.name"] == "hopper"]) is None
    text = report.render("smoke", [], None, None, walker2d=(walker2d.authors_table(), ours))
    assert "## Walker2d: the task the paper did not show" in text and "5 paired" in text
    assert "not run" in report.render("smoke", [], None, None, walker2d=(walker2d.authors_table(), None))


def test_a_task_outside_the_paper_gets_a_row_of_its_own_and_says_so():
    from nsbench.analysis import fig1

    levels = {"ns_knn": 10.0, "ns_ae": 20.0}
    fig, table = fig1.make(pd.DataFrame(_runs("hopper", levels) + _runs("walker2d", levels)))
    shown = [ax for ax in fig.axes if ax.get_visible()]
    assert [ax.get_title() for ax in shown] == ["Hopper", "Walker2d (not in the paper)"]
    rows = {ax.get_subplotspec().rowspan.start for ax in shown}
    assert rows == {0, 1} and set(table["env"]) == {"hopper", "walker2d"}
    assert np.isfinite(table["mean"]).all()
