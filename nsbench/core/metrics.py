"""The per-generation metrics: declared once here, written by the run writer (metrics.csv
columns, in this order), drawn by the learning curve and the recorder, read by the progress line."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Metric:
    name: str
    meaning: str
    panel: str | None = None  # "returns", "novelty", "pressure" or "loss": where the recorder draws it
    label: str | None = None  # legend text


METRICS = (
    Metric("generation", "generation index, from 0"),
    Metric("env_steps", "control steps taken so far, every member and the centre"),
    Metric("wall_time", "seconds the run has computed, over all its pieces if resumed (added by the run writer)"),
    Metric("centre_return", "return of the centre policy theta this generation", "returns", "centre policy"),
    Metric("centre_steps", "control steps of the centre's episode"),
    Metric("pop_return_mean", "mean return of the perturbed members (finite ones)", "returns", "population mean"),
    Metric("pop_return_max", "best return of the perturbed members", "returns", "population max"),
    Metric("novelty_mean", "mean novelty of the members (NaN without novelty)", "novelty", "novelty (mean)"),
    Metric("novelty_max", "largest novelty of the members", "novelty", "novelty (max)"),
    Metric("w", "reward pressure w used for this generation's update", "pressure", "reward pressure w"),
    Metric("model_loss", "autoencoder loss of the last minibatch (NaN for kNN and ES)", "loss", "AE loss"),
    Metric("nonfinite_members", "members whose return or novelty was NaN/Inf (given the worst rank)"),
    Metric("best_return", "best centre return so far (what the reward pressure compares with)"),
    Metric("eval_seconds", "seconds spent evaluating the population"),
    Metric("generation_seconds", "seconds for the whole generation"),
)
COLUMNS = tuple(m.name for m in METRICS)
TIMING = ("wall_time", "eval_seconds", "generation_seconds")  # the only metrics columns that differ between reruns
# w (0 to 1) and the AE's loss (up to thousands) on panels of their own: on one axis w looked flat
PANELS = {p: tuple(m.name for m in METRICS if m.panel == p) for p in ("returns", "novelty", "pressure", "loss")}
LABELS = {m.name: m.label or m.name for m in METRICS}


def summarize(g: int, env_steps: int, centre, pop_returns: np.ndarray, novelty: np.ndarray | None,
              bad: np.ndarray, w: float, model_loss: float | None, best_return: float,
              eval_seconds: float, generation_seconds: float) -> dict:
    """One generation's metrics (all of METRICS but wall_time). `novelty` is None without a scorer."""
    finite = pop_returns[np.isfinite(pop_returns)]
    scored = novelty is not None and bool((~bad).any())
    nan = float("nan")
    return {
        "generation": g,
        "env_steps": env_steps,
        "centre_return": float(centre.returns[0]),
        "centre_steps": int(centre.steps[0]),
        "pop_return_mean": float(finite.mean()) if finite.size else nan,
        "pop_return_max": float(finite.max()) if finite.size else nan,
        "novelty_mean": float(np.mean(novelty[~bad])) if scored else nan,
        "novelty_max": float(np.max(novelty[~bad])) if scored else nan,
        "w": w,
        "model_loss": nan if model_loss is None else float(model_loss),
        "nonfinite_members": int(bad.sum()),
        "best_return": best_return,
        "eval_seconds": eval_seconds,
        "generation_seconds": generation_seconds,
    }
