"""A confirmatory row's robustness table and the sign-flip test's own interval."""

import numpy as np
import pandas as pd

from nsbench.analysis import robustness, stats
from tests.analysis.test_judged import _protocol


def test_the_inverted_sign_flip_interval_is_the_shifts_neither_test_rejects():
    d = np.array([-789.0, 12, -40, -300, 50, -200, -247])
    lo, hi = robustness.sign_flip_interval(d, 0.05)
    assert lo < d.mean() < hi
    for mu, rejected in ((lo - 1, True), (lo + 1, False), (hi - 1, False), (hi + 1, True)):
        p = min(stats.sign_flip_p(d - mu, "greater"), stats.sign_flip_p(d - mu, "less"))
        assert bool(p < 0.05) == rejected, mu


def test_each_row_is_read_under_every_window_and_test(tmp_path):
    p = _protocol(tmp_path)  # hopper, 2a: NSR-KNN - ES, delta 124, seeds 0-7
    rows = []
    for seed in range(8):
        for method, level in (("es", 500.0), ("nsr_knn", 800.0 + seed)):
            for g in range(20):  # NSR-KNN pulls ahead over the last 10% only: the 20% window halves the gap
                value = level if g >= 18 or method == "es" else 500.0
                rows.append({"run_dir": f"{method}/{seed}", "env.name": "hopper", "method.name": method, "seed": seed,
                             "generation": g, "centre_return": value, "evaluation_return": level})
    t = robustness.table(pd.DataFrame(rows), p, "2a").set_index("final")
    assert list(t.index) == ["evaluation (declared)", "trailing 5%", "trailing 10%", "trailing 20%"]
    assert t.loc["trailing 10%", "difference"] == t.loc["evaluation (declared)", "difference"] == 303.5
    assert t.loc["trailing 20%", "difference"] == 303.5 / 2
    assert (t[["sign-flip > delta", "signed-rank > delta", "sign > delta"]].loc["trailing 10%"] < 0.01).all()
    assert (t[["sign-flip < -delta", "signed-rank < -delta", "sign < -delta"]] > 0.5).all().all()
