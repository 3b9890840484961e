"""The paper's two conjectures, tested on the conjectures sweep (Hopper, NS and NSR, 5 seeds):

- Sec. V-B: "the behavior buffer can also be dropped entirely while the learning can be performed
  online using the sampled behaviors at each iteration" -- an equivalence claim: the AE trained on
  each generation alone (novelty.buffer=online) against the AE with its 1000-behaviour buffer,
  two one-sided tests against a margin of 10% of what the buffer arm gained over random (its
  mean minus the task's random anchor). Not claim 5's 10% of the whole reference-to-random span:
  at the quick budget the arms reach a tenth of that span, so such a margin (Hopper: +-125, as
  large as the returns) could only fail if dropping the buffer collapsed to random.
- Sec. VI: sequence models, "devoid of fixed-length assumptions", should encode behaviours better --
  a directional claim: the GRU sequence AE (novelty=seq_ae, points after an episode's end masked)
  against the MLP AE, both with the buffer, one-sided.

Each claim is one row, NS and NSR pooled per seed (as the report's claims 4-5 pool them), so each
is a family of one that 5 seeds can decide. The same buffer question for the sequence AE is asked
too, as its own family (the paper did not pose it). Methods share seeds, so arms pair by seed.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from nsbench.analysis import verdicts
from nsbench.analysis.data import METHOD_LABEL, final_per_run

SWEEP = "conjectures"
TASK = "hopper"
MARGIN_SHARE = 0.10  # of |the buffer arm's mean - random|: equivalence means within a tenth of what it gained
KEYS = ["env.name", "method.name", "novelty.kind", "novelty.buffer", "seed"]
# (label, the paper's words, expect, arm a, arm b, what both arms share)
CLAIMS = (
    ("V-B", "the AE's behaviour buffer can be dropped", "=", {"novelty.buffer": "online"},
     {"novelty.buffer": "archive"}, {"novelty.kind": "ae"}),
    ("VI", "a sequence AE encodes behaviours better than the MLP AE", ">", {"novelty.kind": "seq_ae"},
     {"novelty.kind": "ae"}, {"novelty.buffer": "archive"}),
    ("beyond", "the sequence AE's buffer can be dropped too (not in the paper)", "=", {"novelty.buffer": "online"},
     {"novelty.buffer": "archive"}, {"novelty.kind": "seq_ae"}),
)
COLUMNS = ["conjecture", "comparison", "test", "seeds", "runs", "difference", "ci_low", "ci_high", "margin", "p",
           "p_holm", "p_other_way", "verdict", "seeds_needed"]


def finals(metrics: pd.DataFrame, final: str = "paper") -> pd.DataFrame:
    """One row per run of the sweep with its final performance."""
    return final_per_run(metrics, KEYS, final)


def margin(f: pd.DataFrame, arm: dict, random: float | None) -> float | None:
    """The equivalence margin: MARGIN_SHARE of the arm's mean final above the task's random
    anchor (aggregates.anchors); None without a finite anchor."""
    if random is None or not np.isfinite(random):
        return None
    rows = f[np.logical_and.reduce([f[k] == v for k, v in arm.items()])]
    return MARGIN_SHARE * abs(rows["final"].mean() - random) if len(rows) else None


def table(metrics: pd.DataFrame, final: str = "paper", random: float | None = None) -> pd.DataFrame:
    """Each conjecture's verdict; random: the task's random anchor (aggregates.anchors), which
    sets the equivalence margin (without it the equivalence rows say so and decide nothing)."""
    f = finals(metrics, final)
    rows = []
    for label, words, expect, a, b, shared in CLAIMS:
        text = f"{_arm(a, shared)} - {_arm(b, shared)} (NS and NSR pooled)"
        m = margin(f, {**shared, **b}, random) if expect == "=" else None
        if expect == "=" and m is None:
            rows.append({"conjecture": f"{label}: {words}", "comparison": text, "verdict": "no margin: no anchors"})
            continue
        row = verdicts.compare(f, a, b, expect, text, shared, pooled=("method.name",), margin=m)
        rows.append(verdicts.family([row], [expect]).iloc[0].to_dict() | {"conjecture": f"{label}: {words}"})
    out = pd.DataFrame(rows).rename(columns={"p_other": "p_other_way"})
    return out[[c for c in COLUMNS if c in out]]


def _arm(arm: dict, shared: dict) -> str:
    both = {**shared, **arm}
    kind = {"ae": "AE", "seq_ae": "sequence AE"}[both["novelty.kind"]]
    return f"{kind}, {'no buffer' if both['novelty.buffer'] == 'online' else 'buffer'}"


def per_method(metrics: pd.DataFrame, final: str = "paper") -> pd.DataFrame:
    """Each conjecture's per-seed differences for NS and NSR apart (what the pooled rows average):
    mean, smallest and largest, and how far each method's w ever fell (NSR near 1 is near ES)."""
    f = finals(metrics, final)
    low_w = metrics.groupby("method.name")["w"].min() if "w" in metrics else pd.Series(dtype=float)
    rows = []
    for label, _, _, a, b, shared in CLAIMS:
        for pressure in ("ns", "nsr"):
            def arm(x):
                sel = f[np.logical_and.reduce([f[k] == v for k, v in {**shared, **x}.items()])]
                sel = sel[sel["method.name"].str.startswith(pressure + "_")]
                return sel.groupby("seed")["final"].mean()
            d = (arm(a) - arm(b)).dropna()
            if not len(d):
                continue
            methods = sorted(set(f.loc[f["method.name"].str.startswith(pressure + "_"), "method.name"]))
            rows.append({"conjecture": label, "method": pressure.upper(), "seeds": len(d), "mean difference": d.mean(),
                         "smallest": d.min(), "largest": d.max(),
                         "lowest w": min((low_w.get(m, np.nan) for m in methods), default=np.nan)})
    return pd.DataFrame(rows)


def means(metrics: pd.DataFrame, final: str = "paper") -> pd.DataFrame:
    """Per method and buffer: seeds, mean and median final performance (what the figure shows)."""
    f = finals(metrics, final)
    g = f.groupby(["method.name", "novelty.buffer"])["final"]
    out = pd.DataFrame({"seeds": g.size(), "mean": g.mean(), "median": g.median()}).reset_index()
    out.insert(0, "method", out.pop("method.name").map(lambda m: METHOD_LABEL.get(m, m)))
    return out.rename(columns={"novelty.buffer": "buffer"})


def section(conjectures: tuple | None, md) -> list[str]:
    """The report's section from (table, means), or a line saying the sweep was not run."""
    lines = ["## The paper's conjectures", ""]
    if conjectures is None:
        return lines + ["_Not run: no conjectures sweep at this budget (`make fig-conjectures` runs it: Hopper, "
                        "4 methods x 2 buffers x 5 seeds)._", ""]
    verdict_table, split, mean_table = conjectures
    return lines + [
        "Two claims the paper makes and does not test, on Hopper (`+sweep=conjectures`, `make fig-conjectures`): "
        "Sec. V-B, that the behaviour buffer can be dropped and the AE trained online on each generation "
        "(`novelty.buffer=online`), judged as an equivalence; Sec. VI, that a sequence model encodes behaviours "
        "better (`novelty=seq_ae`, a GRU autoencoder over the BC's points that masks the points after an "
        "episode's end, at its default settings, untuned), judged one-sided. The equivalence margin is 10% of "
        "what the buffer arm gained over random at this budget (its mean minus Hopper's random anchor), not "
        "claim 5's 10% of the whole reference-to-random span, which at this budget is as large as the returns. "
        "NS and NSR are pooled per seed, so each row is a family of one; arms pair by seed. With 5 seeds an "
        "equivalence row can show equivalence but never a difference (the exact test's smallest two-sided p is "
        "2 x 2^-5 > 0.05): *not shown equivalent* is as far as it goes.", "",
        md(verdict_table), "",
        "What the pooled rows average: each method's per-seed differences apart (`lowest w`: how far NSR's "
        "reward weight ever fell; near 1, NSR is near ES and its differences near 0):", "", md(split), "",
        "Final performance per method and buffer:", "", md(mean_table), ""]
