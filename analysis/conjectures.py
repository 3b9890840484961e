"""The paper's two conjectures, tested on the conjectures sweep (Hopper, NS and NSR, 5 seeds):

- Sec. V-B: "the behavior buffer can also be dropped entirely while the learning can be performed
  online using the sampled behaviors at each iteration" -- an equivalence claim: the AE trained on
  each generation alone (novelty.buffer=online) against the AE with its 1000-behaviour buffer,
  two one-sided tests against a margin (the report's claim-5 margin: 10% of the task's
  reference-to-random span).
- Sec. VI: sequence models, "devoid of fixed-length assumptions", should encode behaviours better --
  a directional claim: the GRU sequence AE (novelty=seq_ae, points after an episode's end masked)
  against the MLP AE, both with the buffer, one-sided.

Each claim is one row, NS and NSR pooled per seed (as the report's claims 4-5 pool them), so each
is a family of one that 5 seeds can decide. The same buffer question for the sequence AE is asked
too, as its own family (the paper did not pose it). Methods share seeds, so arms pair by seed.
"""

from __future__ import annotations

import pandas as pd
from nsbench.analysis import verdicts
from nsbench.analysis.data import METHOD_LABEL, final_per_run

SWEEP = "conjectures"
TASK = "hopper"
MARGIN_SHARE = 0.10  # of |reference - random| on the task: claim 5's equivalence margin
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


def table(metrics: pd.DataFrame, final: str = "paper", span: float | None = None) -> pd.DataFrame:
    """Each conjecture's verdict; span: the task's |reference - random| (aggregates.anchors),
    which sets the equivalence margin (without it the equivalence rows say so and decide nothing)."""
    f = finals(metrics, final)
    rows = []
    for label, words, expect, a, b, shared in CLAIMS:
        text = f"{_arm(a, shared)} - {_arm(b, shared)} (NS and NSR pooled)"
        if expect == "=" and span is None:
            rows.append({"conjecture": f"{label}: {words}", "comparison": text, "verdict": "no margin: no anchors"})
            continue
        row = verdicts.compare(f, a, b, expect, text, shared, pooled=("method.name",),
                               margin=MARGIN_SHARE * span if expect == "=" else None)
        rows.append(verdicts.family([row], [expect]).iloc[0].to_dict() | {"conjecture": f"{label}: {words}"})
    out = pd.DataFrame(rows).rename(columns={"p_other": "p_other_way"})
    return out[[c for c in COLUMNS if c in out]]


def _arm(arm: dict, shared: dict) -> str:
    both = {**shared, **arm}
    kind = {"ae": "AE", "seq_ae": "sequence AE"}[both["novelty.kind"]]
    return f"{kind}, {'no buffer' if both['novelty.buffer'] == 'online' else 'buffer'}"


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
    verdict_table, mean_table = conjectures
    return lines + [
        "Two claims the paper makes and does not test, on Hopper (`+sweep=conjectures`, `make fig-conjectures`): "
        "Sec. V-B, that the behaviour buffer can be dropped and the AE trained online on each generation "
        "(`novelty.buffer=online`), judged as an equivalence within the margin; Sec. VI, that a sequence model "
        "encodes behaviours better (`novelty=seq_ae`, a GRU autoencoder over the BC's points that masks the "
        "points after an episode's end), judged one-sided. NS and NSR are pooled per seed, so each row is a "
        "family of one; arms pair by seed. With 5 seeds an equivalence row can show equivalence but never a "
        "difference (the exact test's smallest two-sided p is 2 x 2^-5 > 0.05): *not shown equivalent* is "
        "as far as it goes.", "",
        md(verdict_table), "", "Final performance per method and buffer:", "", md(mean_table), ""]
