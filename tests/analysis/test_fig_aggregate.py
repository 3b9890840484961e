"""The aggregate figure on synthetic results: normalised by random and the authors' ES."""

import pandas as pd
import pytest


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
