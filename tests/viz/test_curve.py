"""The run's own figure: each quantity on an axis of its own, labelled, so no reader takes novelty's
scale for w's (the figure once drew them on twin axes of one panel)."""

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from nsbench.core.metrics import LABELS
from nsbench.viz.curve import draw_run, plot_run


def _metrics(novelty: bool) -> pd.DataFrame:
    g = np.arange(12)
    return pd.DataFrame({"generation": g, "centre_return": g * 2.0, "pop_return_mean": g * 1.0,
                         "pop_return_max": g * 3.0, "novelty_mean": g * 50.0 if novelty else np.nan,
                         "w": np.where(g < 6, 1.0, 0.5)})


def _lines(ax):
    return [line.get_ydata().tolist() for line in ax.get_lines()]


def test_a_novelty_run_draws_returns_novelty_and_w_each_in_its_own_labelled_panel():
    df = _metrics(novelty=True)
    fig = draw_run(df, "t")
    try:
        top, nov, w = fig.axes  # three panels, no twin axis
        assert [t.get_text() for t in top.get_legend().get_texts()] == [
            LABELS["centre_return"], LABELS["pop_return_mean"], LABELS["pop_return_max"]]
        assert (nov.get_ylabel(), _lines(nov)) == (LABELS["novelty_mean"], [df["novelty_mean"].tolist()])
        assert (w.get_ylabel(), _lines(w)) == (LABELS["w"], [df["w"].tolist()])
        assert w.get_xlabel() == "generation" and w.get_ylim() == (-0.05, 1.05)
    finally:
        plt.close(fig)


def test_a_run_without_novelty_has_no_novelty_panel(tmp_path):
    df = _metrics(novelty=False)
    df.to_csv(tmp_path / "metrics.csv", index=False)
    out = plot_run(tmp_path / "metrics.csv", tmp_path / "curve.png", "es")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    fig = draw_run(df, "es")
    try:
        assert [ax.get_ylabel() for ax in fig.axes] == ["episode return", LABELS["w"]]
    finally:
        plt.close(fig)
