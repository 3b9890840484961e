"""The maze figure (make fig-maze): is ES trapped where novelty escapes? (a) the fraction of runs
whose population has reached the goal, by generation; (b) the centre policy's return (above 0: the
goal was reached, envs/point_maze.py); (c) where every evaluated member's episode ended, over the
maze's walls, one panel per method (the picture of the novelty-search papers)."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.gridspec import GridSpec
from matplotlib.patches import Circle, Rectangle

from nsbench.analysis import plots  # the Agg backend and draw_bands
from nsbench.analysis.data import METHOD_COLOR as METHOD_COLORS
from nsbench.analysis.data import METHOD_LABEL as METHOD_LABELS
from nsbench.envs import point_maze
from nsbench.results.bundle import END_POINTS

SWEEPS = ["maze"]
METHODS = ["es", "ns_knn", "ns_ae", "nsr_knn", "nsr_ae"]


def reached_by_generation(metrics: pd.DataFrame) -> pd.DataFrame:
    """Per run and generation: has any member (or the centre) reached the goal so far?"""
    m = metrics.sort_values(["run_dir", "generation"]).copy()
    hit = (m["pop_return_max"] > 0) | (m["centre_return"] > 0)
    m["reached"] = hit.groupby(m["run_dir"]).cummax()
    return m[["run_dir", "method.name", "seed", "generation", "reached", "centre_return"]]


def summary(reached: pd.DataFrame) -> pd.DataFrame:
    rows = []
    for method, runs in reached.groupby("method.name"):
        first = runs[runs["reached"]].groupby("run_dir")["generation"].min()
        centre = runs.groupby("run_dir")["centre_return"].max() > 0
        rows.append({"method": method, "runs": runs["run_dir"].nunique(), "reached": len(first),
                     "first_generation_median": float(first.median()) if len(first) else np.nan,
                     "centre_reached": int(centre.sum()), "generations": int(runs["generation"].max()) + 1})
    order = {m: i for i, m in enumerate(METHODS)}
    return pd.DataFrame(rows).sort_values("method", key=lambda s: s.map(order)).reset_index(drop=True)


def draw_maze(ax) -> None:
    for _, x, y, hx, hy in point_maze.walls():
        ax.add_patch(Rectangle((x - hx, y - hy), 2 * hx, 2 * hy, color="0.35", zorder=3))
    ax.add_patch(Circle(tuple(point_maze.GOAL), point_maze.GOAL_RADIUS, color="gold", alpha=0.7, zorder=2))  # no method is gold
    ax.plot([0], [0], marker="*", color="black", markersize=10, zorder=4)
    ax.set_xlim(-5.3, 5.3)
    ax.set_ylim(-4.3, 7.3)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])


def make(metrics: pd.DataFrame, reference=None):
    reached = reached_by_generation(metrics)
    methods = [m for m in METHODS if m in set(reached["method.name"])]
    fig = plt.figure(figsize=(17, 8.2))
    gs = GridSpec(2, 10, figure=fig, height_ratios=[1, 1.15])
    ax_a, ax_c = fig.add_subplot(gs[0, :5]), fig.add_subplot(gs[0, 5:])
    bands = []
    for method in methods:
        runs = reached[reached["method.name"] == method]
        frac = runs.groupby("generation")["reached"].mean()
        ax_a.step(frac.index, frac.values, where="post", color=METHOD_COLORS.get(method), label=METHOD_LABELS.get(method, method))
        curve = runs.groupby("generation")["centre_return"]
        med, lo, hi = curve.median(), curve.quantile(0.25), curve.quantile(0.75)
        ax_c.plot(med.index, med.values, color=METHOD_COLORS.get(method), label=METHOD_LABELS.get(method, method))
        bands.append((med.index, lo.values, hi.values, METHOD_COLORS.get(method)))
    plots.draw_bands(ax_c, bands)
    n = reached.groupby("method.name")["run_dir"].nunique()
    ax_a.set(title=f"(a) runs whose population has reached the goal (of {n.max()} per method;\na line not seen lies "
                   "under another's)",
             xlabel="generation", ylabel="fraction of runs", ylim=(-0.03, 1.03))
    ax_a.legend(fontsize=9, **plots.BELOW(len(methods)))  # outside the data, as in every figure
    ax_c.set(title="(b) centre's return (median, IQR over seeds; > 0: at the goal;\na line not seen lies under "
                   "another's)", xlabel="generation",
             ylabel="return")
    ax_c.axhline(0, color="0.6", lw=0.8)
    for i, method in enumerate(methods):
        ax = fig.add_subplot(gs[1, 2 * i: 2 * i + 2])
        draw_maze(ax)
        kept = metrics.loc[metrics["method.name"] == method].sort_values(["run_dir", "generation"])
        points = [p[:, :2] for p in kept.get(END_POINTS, []) if p is not None]
        if points:
            p = np.concatenate(points)
            ax.scatter(p[:, 0], p[:, 1], s=1.5, alpha=0.25, color=METHOD_COLORS.get(method), lw=0, zorder=1)
        ax.set_title(f"(c) {METHOD_LABELS.get(method, method)}: where episodes ended", fontsize=10)
    fig.suptitle("The deceptive maze: the straight way to the goal (gold) ends at the cup's wall; "
                 "start: black star", fontsize=12)
    fig.tight_layout()
    return fig, summary(reached)
