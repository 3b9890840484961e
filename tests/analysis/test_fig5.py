"""Fig 5 on synthetic results: the two ablations told apart by the sweep that ran them."""

import pandas as pd

from nsbench.analysis import fig5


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
