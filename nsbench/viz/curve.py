"""The figure every run writes next to its results (learning_curve.png), from its metrics.csv; the
runner names both files (nsbench/results/run_folder.py). One panel per quantity, each on its own
labelled axis (no twin axes: novelty and w share no scale)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from nsbench.core.metrics import LABELS  # noqa: E402

RETURNS = {"centre_return": dict(color="tab:red", linewidth=1.6),
           "pop_return_mean": dict(color="tab:blue", linewidth=1),
           "pop_return_max": dict(color="tab:blue", linewidth=0.6, alpha=0.5)}


def draw_run(df: pd.DataFrame, title: str) -> plt.Figure:
    """Centre return with the population's mean and max; below, the members' mean novelty (a run
    with novelty) and the reward pressure w, each in a panel of its own."""
    novelty = bool(df["novelty_mean"].notna().any())
    heights = [3, 1.2, 1.2] if novelty else [3, 1.2]
    fig, axes = plt.subplots(len(heights), 1, figsize=(7, 1.4 + 1.05 * sum(heights)), sharex=True,
                             height_ratios=heights)
    top = axes[0]
    for name, style in RETURNS.items():
        top.plot(df["generation"], df[name], label=LABELS[name], **style)
    top.set_ylabel("episode return")
    top.legend(fontsize=8)
    top.set_title(title, fontsize=10)
    if novelty:
        axes[1].plot(df["generation"], df["novelty_mean"], color="tab:orange", linewidth=1)
        axes[1].set_ylabel(LABELS["novelty_mean"], fontsize=9)
    axes[-1].plot(df["generation"], df["w"], color="k", linewidth=1.2)
    axes[-1].set_ylim(-0.05, 1.05)
    axes[-1].set_ylabel(LABELS["w"], fontsize=9)
    axes[-1].set_xlabel("generation")
    fig.align_ylabels(axes)
    fig.tight_layout()
    return fig


def plot_run(metrics: Path, out: Path, title: str) -> Path:
    """The run's figure from its metrics.csv, written to `out`."""
    fig = draw_run(pd.read_csv(metrics), title)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
