"""The two kinds of panel the paper uses: learning curves with bands, and box plots of
final performance with every seed drawn as a point."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.colors import to_rgb  # noqa: E402

from nsbench.analysis import stats  # noqa: E402
from nsbench.analysis.data import METHOD_COLOR, METHOD_LABEL, TASK_ORDER, task_label  # noqa: E402
from nsbench.core.final import FINAL_DEFINITIONS  # noqa: E402

SMOOTH = 10  # generations of trailing mean applied to our curves (the authors logged 50)


COLUMNS = 4  # panels per row
OTHER_COLORS = ("C9", "C8", "C6", "k")  # a hue that is not a method (hidden layout, autoencoder)


def BELOW(entries: int) -> dict:  # noqa: N802 -- used like a constant: ax.legend(**BELOW(n))
    """Legend keywords that put it under its panel's x label, outside the data, in up to 3 columns."""
    return {"loc": "upper center", "bbox_to_anchor": (0.5, -0.27), "ncol": max(1, min(entries, 3)), "frameon": False}


def grid(n: int, width: float = 4.2, height: float = 3.4, columns: int = COLUMNS):
    cols = min(n, columns)
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(width * cols, height * rows + 0.8), squeeze=False)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    return fig, list(axes.flat[:n])


def suptitle(fig: plt.Figure, text: str, fontsize: float = 9) -> None:
    """The figure's title, each line wrapped to the figure's width (a one- or two-panel figure,
    budget=long's two tasks say, would cut a line made for four panels)."""
    import textwrap

    chars = max(30, int(fig.get_figwidth() * 115 / fontsize))  # ~0.6 em per character, and a margin
    fig.suptitle("\n".join(textwrap.fill(line, chars) for line in text.split("\n")), fontsize=fontsize)


def learning_curves(metrics: pd.DataFrame, methods: list[str], tasks: list[str], title: str,
                    reference: pd.DataFrame | None = None) -> tuple[plt.Figure, pd.DataFrame]:
    """One panel per task; per method the mean centre return over seeds with a 95% bootstrap
    band; the authors' runs dashed, over the same generation range."""
    paper = [t for t in tasks if t in TASK_ORDER]
    extra = [t for t in tasks if t not in TASK_ORDER]  # tasks the paper did not show: a row of their own
    fig, axes = grid(len(paper) + (-len(paper) % COLUMNS if paper and extra else 0) + len(extra))
    axes = axes[:len(paper)] + axes[len(axes) - len(extra):]
    for ax in fig.axes:
        ax.set_visible(ax in axes)
    rows = []
    for ax, task in zip(axes, paper + extra):
        sub = metrics[metrics["env.name"] == task]
        max_gen = 0
        bands = []
        for method in methods:
            m = sub[sub["method.name"] == method]
            if m.empty:
                continue
            wide = m.pivot_table(index="seed", columns="generation", values="centre_return")
            smooth = wide.T.rolling(SMOOTH, min_periods=1).mean().T.to_numpy()
            mean, lo, hi = stats.band(smooth)
            gens = wide.columns.to_numpy()
            max_gen = max(max_gen, int(gens.max()))
            color = METHOD_COLOR.get(method)
            ax.plot(gens, mean, color=color, label=f"{METHOD_LABEL.get(method, method)} (n={len(wide)})")
            bands.append((gens, lo, hi, color))
            rows.append(pd.DataFrame({"source": "nsbench", "env": task, "method": method, "generation": gens,
                                      "mean": mean, "ci_low": lo, "ci_high": hi, "n_seeds": len(wide)}))
        draw_bands(ax, bands)
        if reference is not None:
            for method in methods:
                r = reference[(reference["env"] == task) & (reference["method"] == method)
                              & (reference["iteration"] <= max(max_gen, 1))]
                if r.empty:
                    continue
                g = r.groupby("iteration")["ret"]
                ax.plot(g.mean().index, g.mean().to_numpy(), color=METHOD_COLOR.get(method), linestyle="--",
                        linewidth=1, label=f"{METHOD_LABEL.get(method, method)}, authors' runs, gym v2")
                rows.append(pd.DataFrame({"source": "authors (gym v2)", "env": task, "method": method,
                                          "generation": g.mean().index, "mean": g.mean().to_numpy(),
                                          "ci_low": np.nan, "ci_high": np.nan, "n_seeds": g.count().to_numpy()}))
        ax.set_title(task_label(task))
        ax.set_xlabel("generation")
        ax.set_ylabel("centre-policy return")
        ax.legend(fontsize=7, **BELOW(2))  # below the panel: inside, it covered the authors' curves
    suptitle(fig, f"{title}\nmean over seeds, 95% bootstrap band; ours: {SMOOTH}-generation trailing mean; "
             "authors: 50-iteration trailing mean as logged; a line not seen lies under another's")
    fig.tight_layout()
    return fig, pd.concat(rows, ignore_index=True) if rows else pd.DataFrame()


def tint(color) -> np.ndarray:
    """A band's fill: its colour a fifth of the way from white."""
    return 0.2 * np.asarray(to_rgb(color)) + 0.8


def draw_bands(ax, bands: list[tuple]) -> None:
    """Bands, each (x, lo, hi, colour), as opaque tints of their colour under thin edges in it, the
    widest first. Translucent fills mixed where they overlapped, and identical runs (NSR until its
    w leaves 1 is ES) stacked three into a brown that is no method's colour; an opaque tint hides
    what lies under it, so every band's edges are drawn over all the tints (opaque too: stacked
    translucent edges mixed)."""
    bands = sorted(bands, key=lambda b: -np.nanmean(np.asarray(b[2], float) - np.asarray(b[1], float)))
    for x, lo, hi, color in bands:
        ax.fill_between(np.asarray(x), lo, hi, color=tint(color), linewidth=0, zorder=1)
    for x, lo, hi, color in bands:  # a collection, not lines: legends and ax.get_lines() keep the means only
        edges = [np.column_stack([np.asarray(x, float), np.asarray(e, float)]) for e in (lo, hi)]
        ax.add_collection(LineCollection(edges, colors=[color], linewidths=0.6, zorder=1.5))


def box_panels(panels: list[tuple[str, pd.DataFrame, str, str]], hue: str | None,
               title: str, final: str = "paper") -> tuple[plt.Figure, pd.DataFrame]:
    """One panel per (label, subset, x column, x label[, its own hue]): boxes of the subset's
    `final` column per x value (and per hue), each seed drawn as a point. Returns the figure and
    the plotted table."""
    fig, axes = grid(len(panels))
    table = []
    for ax, (label, sub, x, xlabel, *own) in zip(axes, panels):
        table += box_panel(ax, label, sub, x, xlabel, own[0] if own else hue)
    suptitle(fig, f"{title}\nfinal performance = {FINAL_DEFINITIONS[final]}; each point is one seed")
    fig.tight_layout()
    return fig, pd.DataFrame(table)


def box_panel(ax, label: str, sub: pd.DataFrame, x: str, xlabel: str, hue: str | None) -> list[dict]:
    """One panel of box_panels on `ax`; the plotted rows."""
    table = []
    xs = sorted(sub[x].unique(), key=lambda v: (float(v) if _numeric(v) else str(v)))
    hues = sorted(sub[hue].unique(), key=str) if hue else [None]
    width = 0.8 / len(hues)
    ticks = []
    for i, xv in enumerate(xs):
        ticks.append(i)
        for j, hv in enumerate(hues):
            vals = sub[(sub[x] == xv) & ((sub[hue] == hv) if hue else True)]["final"].to_numpy()
            if vals.size == 0:
                continue
            pos = i - 0.4 + width * (j + 0.5)
            # a method's own colour; any other hue's from colours no method has, so that in a figure with
            # both kinds of panel (the conjectures) one colour never means two things
            color = METHOD_COLOR.get(hv, f"C{j}") if hue == "method.name" else OTHER_COLORS[j % len(OTHER_COLORS)]
            ax.boxplot(vals, positions=[pos], widths=width * 0.8, patch_artist=True,
                       boxprops={"facecolor": color, "alpha": 0.35}, medianprops={"color": "k"},
                       showfliers=False)
            jitter = np.linspace(-width * 0.25, width * 0.25, vals.size) if vals.size > 1 else [0.0]
            ax.scatter(pos + np.asarray(jitter), vals, s=12, color=color, zorder=3,
                       label=METHOD_LABEL.get(hv, str(hv)) if (hue and i == 0) else None)
            table.append({"panel": label, "x": x, "x_value": xv, **({hue: hv} if hue else {}),
                          "n_seeds": vals.size,
                          "median": float(np.median(vals)), "mean": float(np.mean(vals)),
                          "values": ";".join(f"{v:.6g}" for v in vals)})
    ax.set_xticks(ticks)
    ax.set_xticklabels([str(v) for v in xs])
    ax.set_xlabel(xlabel)
    ax.set_ylabel("final performance")
    ax.set_title(label)
    if hue:  # below the panel: a legend inside covered boxes and points
        ax.legend(title={"method.name": "method", "novelty.hidden": "hidden"}.get(hue, hue), fontsize=7,
                  title_fontsize=7, **BELOW(len(hues)))
    return table


def _numeric(v) -> bool:
    try:
        float(v)
        return True
    except (TypeError, ValueError):
        return False
