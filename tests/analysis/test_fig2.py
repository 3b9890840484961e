"""Fig 2 on synthetic results: the authors' runs overlaid, the bands' colours."""

import numpy as np

from nsbench.analysis import fig2
from tests.analysis.synthetic import synthetic_curves


def test_fig2_overlays_the_authors_runs_labelled():
    from nsbench.analysis.data import reference_curves

    df = synthetic_curves(tasks=("hopper",), methods=("es", "nsr_knn", "nsr_ae"))
    fig, table = fig2.make(df, reference=reference_curves())
    labels = [ln.get_label() for ln in fig.axes[0].get_lines()]
    assert sum("authors' runs, gym v2" in lab for lab in labels) == 3
    assert set(table["source"]) == {"nsbench", "authors (gym v2)"}
    assert table[table.source == "authors (gym v2)"]["generation"].max() <= 19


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
