"""Synthetic learning curves with known values, for the figure tests (the make targets:
integration/test_make_figures.py)."""

import pandas as pd


def synthetic_curves(tasks=("hopper", "half_cheetah"), methods=("ns_knn", "ns_ae"), seeds=3, gens=20):
    rows = []
    for t in tasks:
        for mi, m in enumerate(methods):
            for s in range(seeds):
                for g in range(gens):
                    rows.append({"env.name": t, "method.name": m, "seed": s, "generation": g,
                                 "centre_return": 10.0 * mi + s + 0.0 * g, "run_dir": f"/r/{t}/{m}/{s}"})
    return pd.DataFrame(rows)
