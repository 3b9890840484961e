"""Aggregates across tasks and seeds, as defined by rliable (Agarwal et al., "Deep RL at the
Edge of the Statistical Precipice", NeurIPS 2021; google-research/rliable): IQM and mean of
normalised scores with stratified-bootstrap confidence intervals, the probability of
improvement P(X > Y), and performance profiles. rliable itself cannot be installed beside
this project's pandas 3 (it pins arch < 8, whose import fails there), so the same estimators
are written here on numpy and scipy, following rliable's definitions:

- scores are a (runs, tasks) matrix per method; the stratified bootstrap resamples runs with
  replacement within each task (rliable's StratifiedBootstrap), percentile 95% intervals;
- IQM: the 25%-trimmed mean of all runs x tasks scores (metrics.aggregate_iqm);
- P(X > Y): per task, the share of (run of X, run of Y) pairs where X's score is higher, ties
  counting 1/2 (the Mann-Whitney U statistic over m n), averaged over tasks
  (metrics.probability_of_improvement);
- performance profile: the share of runs, pooled over tasks, whose score exceeds tau.

Normalised score, one scale for every task: (final - random) / (reference - random), where
"random" is nsbench's own centre at generation 0 (a random initialisation) averaged over runs,
and "reference" is the authors' ES final mean (analysis/reference/configurations.csv) clipped to
the most a run can score on the runs' episode cap (InvertedPendulum: their 5000-step episodes
score 5000, nsbench's 1000-step ones at most 1000), see `anchors`.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import stats as sps

from nsbench.analysis.stats import BOOTSTRAP_SEED, N_RESAMPLES


def iqm(scores: np.ndarray) -> float:
    return float(sps.trim_mean(np.asarray(scores).ravel(), 0.25))


def mean(scores: np.ndarray) -> float:
    return float(np.mean(scores))


def probability_of_improvement(x: np.ndarray, y: np.ndarray) -> float:
    """x, y: (runs, tasks) matrices (runs may differ in number)."""
    per_task = []
    for t in range(x.shape[1]):
        a, b = x[:, t][:, None], y[:, t][None, :]
        per_task.append(float(((a > b) + 0.5 * (a == b)).mean()))
    return float(np.mean(per_task))


def _resample(m: np.ndarray, rng) -> np.ndarray:
    """Stratified: runs drawn with replacement within each task (column)."""
    idx = rng.integers(0, m.shape[0], size=m.shape)
    return np.take_along_axis(m, idx, axis=0)


def interval(statistic, *matrices, reps: int = N_RESAMPLES) -> tuple[float, float, float]:
    """(point estimate, 2.5%, 97.5%) of statistic(*matrices) under the stratified bootstrap."""
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    point = statistic(*matrices)
    boot = [statistic(*(_resample(m, rng) for m in matrices)) for _ in range(reps)]
    lo, hi = np.percentile(boot, [2.5, 97.5])
    return float(point), float(lo), float(hi)


def performance_profile(scores: np.ndarray, taus: np.ndarray, reps: int = N_RESAMPLES // 4):
    """(share of runs above each tau, its 2.5% and 97.5% bands)."""
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    share = lambda m: (m.ravel()[:, None] > taus[None, :]).mean(0)  # noqa: E731
    boot = np.stack([share(_resample(scores, rng)) for _ in range(reps)])
    return share(scores), np.percentile(boot, 2.5, axis=0), np.percentile(boot, 97.5, axis=0)


# The most one control step can earn (an upper bound of the task's reward), where the task has one:
# a run's return can never exceed it times the episode cap.
AUTHORS_CAP = 1000  # the authors' episode cap on the locomotion tasks (their configs' max_episode_steps)
BEST_STEP_REWARD = {"inverted_pendulum": 1.0, "inverted_double_pendulum": 10.0}  # gymnasium: 1 alive; 10 alive bonus less penalties


def anchors(metrics: pd.DataFrame, reference: pd.DataFrame) -> pd.DataFrame:
    """Per task: the random (0) and reference (1) anchors of the normalised score, and where the
    reference comes from. `reference`: the authors' configurations table."""
    es = reference[reference["method"] == "es"].set_index("env")["best_final_mean"]
    rows = []
    for task, g in metrics.groupby("env.name"):
        if task not in es.index:
            continue
        cap = int(g["env.max_episode_steps"].max()) if "env.max_episode_steps" in g else None
        ref, source = float(es[task]), "authors' ES final"
        bound = BEST_STEP_REWARD.get(task)
        if bound is not None and cap is not None and bound * cap < ref:
            ref, source = bound * cap, f"authors' ES final ({es[task]:g}) clipped to {bound:g} x {cap} steps"
        elif bound is None and cap is not None and cap != AUTHORS_CAP:
            ref, source = float("nan"), (f"none: the authors' ES final is for {AUTHORS_CAP}-step episodes and this "
                                         f"task has no per-step bound to rescale it to {cap}")
        rows.append({"task": task, "random": float(g.loc[g["generation"] == 0, "centre_return"].mean()),
                     "reference": ref, "reference from": source, "episode cap": cap})
    return pd.DataFrame(rows)


def normalised_matrices(finals: pd.DataFrame, random_scores: dict, anchors: dict) -> tuple[dict, list, list]:
    """{method: (seeds, tasks) normalised scores, rows = the seeds every method has on every task},
    the tasks every method has, and the (method, task) pairs left out because a method lacks
    them. Two runs of one (method, task, seed) are an error."""
    anchors = {t: v for t, v in anchors.items() if np.isfinite(v)}  # a task with no reference on this cap: out
    tasks_by_method = {m: set(g["env.name"]) for m, g in finals.groupby("method.name")}
    tasks = sorted(set.intersection(*tasks_by_method.values()) & set(anchors) & set(random_scores)) \
        if tasks_by_method else []
    missing = sorted((m, t) for m, ts in tasks_by_method.items()
                     for t in (set.union(*tasks_by_method.values()) - ts))
    dup = finals[finals.duplicated(["method.name", "env.name", "seed"], keep=False)]
    if len(dup):
        raise ValueError(f"two runs of one method, task and seed: {', '.join(map(str, dup['run_dir'].iloc[:2]))}")
    kept = finals[finals["env.name"].isin(tasks)]
    wide = {m: g.pivot_table(index="seed", columns="env.name", values="final")[tasks].dropna()
            for m, g in kept.groupby("method.name")}
    seeds = sorted(set.intersection(*(set(w.index) for w in wide.values()))) if wide else []
    lo = np.array([random_scores[t] for t in tasks])
    hi = np.array([anchors[t] for t in tasks])
    out = {m: (w.loc[seeds].to_numpy() - lo) / np.where(hi != lo, hi - lo, 1.0) for m, w in wide.items()}
    return out, tasks, missing


def paired_probability_of_improvement(x: np.ndarray, y: np.ndarray) -> float:
    """P(X > Y) for methods run on the same seeds (rows aligned): per task, the share of seeds on
    which X scores higher than Y (ties 1/2), averaged over tasks. Identical runs give exactly 0.5."""
    return float(np.mean((x > y) + 0.5 * (x == y)))


def paired_interval(statistic, x: np.ndarray, y: np.ndarray, reps: int = N_RESAMPLES) -> tuple[float, float, float]:
    """As `interval`, resampling seeds jointly for both methods (within each task), so the pairing holds."""
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    point = statistic(x, y)
    boot = []
    for _ in range(reps):
        idx = rng.integers(0, x.shape[0], size=x.shape)
        boot.append(statistic(np.take_along_axis(x, idx, 0), np.take_along_axis(y, idx, 0)))
    lo, hi = np.percentile(boot, [2.5, 97.5])
    return float(point), float(lo), float(hi)
