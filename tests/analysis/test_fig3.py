"""Fig 3 on synthetic results: its boxes and points are its table's."""

import numpy as np
import pandas as pd
import pytest

from nsbench.analysis import fig3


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
