"""When NSR's w first leaves 1: read per run from the metrics, as the report's section shows it."""

import pandas as pd
from nsbench.analysis import pressure


def _run(run_dir, method, ws, task="hopper"):
    return pd.DataFrame({"run_dir": run_dir, "env.name": task, "method.name": method, "seed": 0,
                         "generation": range(len(ws)), "w": ws})


def test_first_generation_below_one_lowest_w_and_w_at_the_end_per_task_and_method():
    metrics = pd.concat([
        _run("a", "nsr_ae", [1, 1, 1, 0.95, 0.9, 1.0]),  # falls at 3, back to 1 by the end
        _run("b", "nsr_ae", [1, 1, 0.95, 0.95, 0.95, 0.95]),  # falls at 2 and stays
        _run("c", "nsr_ae", [1] * 6),  # never moves
        _run("d", "nsr_knn", [1] * 6),
        _run("e", "es", [1, 0.5, 0.5, 0.5, 0.5, 0.5]),  # not NSR: left out
        _run("f", "nsr_ae", [1, 0.5, 0.5, 0.5, 0.5, 0.5], task="half_cheetah"),
    ], ignore_index=True).sample(frac=1, random_state=0)  # row order must not matter
    t = pressure.table(metrics).set_index(["task", "method"])
    ae = t.loc[("Hopper", "NSR-AE")]
    assert (ae["runs"], ae["w left 1 in"], ae["first generation (median)"], ae["first generation (range)"]) == \
        (3, 2, 2.5, "2-3")
    assert (ae["lowest w"], ae["w at the end (median)"]) == (0.9, 1.0)  # ends 1.0, 0.95, 1
    assert ae["generations with w < 1 (median, range)"] == "33% (0-67%)"  # 2, 4 and 0 of 6 generations
    knn = t.loc[("Hopper", "NSR-KNN")]
    assert (knn["w left 1 in"], knn["first generation (range)"]) == (0, "-") and pd.isna(knn["first generation (median)"])
    assert list(t.index) == [("HalfCheetah", "NSR-AE"), ("Hopper", "NSR-KNN"), ("Hopper", "NSR-AE")]
    assert "ES" not in set(t.index.get_level_values("method"))


def test_no_nsr_runs_no_section():
    assert pressure.section(pressure.table(_run("e", "es", [1, 1])), str) == []
