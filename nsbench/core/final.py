"""What "final performance" means: the one definition every summary, report and verdict uses, and
the authors' box-plot value beside it (analysis --final authors). nsbench.results re-exports it."""

from __future__ import annotations

import math

import numpy as np

FINAL_FRACTION = 0.1
FINAL_DEFINITION = "mean centre-policy return over the last 10% of generations"
FINAL_DEFINITIONS = {
    "paper": FINAL_DEFINITION,
    # analysis option --final authors: what the authors' box plots computed (their plotting script
    # at 612a1c7): np.mean(data[:-100]) of the 50-iteration trailing mean, i.e. every value but
    # the last 100 (a defect: they meant the last 100)
    "authors": "the authors' box-plot value: mean of the 50-generation trailing mean without its last 100 values",
}
TRAILING_WINDOW = 50  # the authors logged a 50-iteration trailing mean
def trailing_mean(x, window: int = TRAILING_WINDOW) -> np.ndarray:
    """Value g: the mean of x[g-window+1 .. g], the front padded with x[0]: the authors' logged
    score at iteration g (core_components/utility.py rolling_mean at 612a1c7 over the returns
    after updates 1, 2, ...: their value at iteration k is the mean after updates k-49..k; a
    generation's iteration is `updates_done`)."""
    x = np.asarray(x, dtype=np.float64)
    if x.size == 0:
        return x
    padded = np.r_[np.full(window, x[0]), x]
    return np.convolve(padded, np.ones(window) / window, "valid")[1 : x.size + 1]


def updates_done(generation, centre_eval: str | None = "with_population"):
    """How many ES updates the centre logged at `generation` has had: the authors' iteration
    index it lines up with (their iteration k: returns after updates k-49..k, reference README).
    es.centre_eval=with_population logs theta_g (g updates); after_update logs theta_{g+1}."""
    return generation + (1 if centre_eval == "after_update" else 0)


def final_performance(centre_returns, definition: str = "paper") -> float:
    """The one definition of 'final performance' used everywhere (FINAL_DEFINITIONS; "paper"
    unless an analysis is asked for the authors' box-plot value)."""
    x = np.asarray(centre_returns, dtype=np.float64)
    if definition not in FINAL_DEFINITIONS:
        raise ValueError(f"final={definition!r}: allowed are {', '.join(FINAL_DEFINITIONS)}")
    if x.size == 0:
        return float("nan")
    if definition == "authors":  # their series starts after the first update: one value fewer
        kept = trailing_mean(x)[:-101]
        return float(kept.mean()) if kept.size else float("nan")
    k = max(1, math.ceil(FINAL_FRACTION * x.size))
    return float(x[-k:].mean())
