"""Fig 1 on synthetic results with known values."""

import numpy as np

from nsbench.analysis import fig1
from tests.analysis.synthetic import synthetic_curves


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
