"""The figure every run writes next to its results (learning_curve.png), from its metrics.csv; the
runner names both files (nsbench/results/run_folder.py)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from nsbench.core.metrics import LABELS  # noqa: E402


def plot_run(metrics: Path, out: Path, title: str) -> Path:
    """Centre return with the population's mean and max; novelty and w below."""
    df = pd.read_csv(metrics)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True, height_ratios=[3, 1.4])
    styles = {"centre_return": dict(color="tab:red", linewidth=1.6),
              "pop_return_mean": dict(color="tab:blue", linewidth=1),
              "pop_return_max": dict(color="tab:blue", linewidth=0.6, alpha=0.5)}
    for name, style in styles.items():
        top.plot(df["generation"], df[name], label=LABELS[name], **style)
    top.set_ylabel("episode return")
    top.legend(fontsize=8)
    top.set_title(title, fontsize=10)
    bottom.plot(df["generation"], df["w"], color="k", label=LABELS["w"])
    bottom.set_ylim(-0.05, 1.05)
    bottom.set_ylabel("w")
    bottom.set_xlabel("generation")
    if df["novelty_mean"].notna().any():
        ax2 = bottom.twinx()
        ax2.plot(df["generation"], df["novelty_mean"], color="tab:orange", linewidth=1)
        ax2.set_ylabel(LABELS["novelty_mean"], color="tab:orange")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
