"""Claim 6, the novelty cost: the bench's novelty timings (results/bench/novelty.json, or a
bundle's copy) read into a table, and the report's section judging their log-log slopes."""

from __future__ import annotations

import json

import pandas as pd
from nsbench.analysis import stats

CLAIM = "## 6. Novelty cost: O(archive size) per query for kNN, independent of buffer size for AE."


def read(text: str | None, where: str = "bench/novelty.json") -> pd.DataFrame | None:
    """Claim 6 from the bench's novelty timings (BC dim 100, 50 queries; the JSON text of
    bench/novelty.json, from a results root or a bundle); None if not measured."""
    if text is None:
        return None
    try:
        rows = json.loads(text)["rows"]
        cost = pd.DataFrame({"size": [r["archive_size"] for r in rows], "knn_ms": [r["knn_score_ms"] for r in rows],
                             "ae_ms": [r["ae_score_ms"] for r in rows]})
        if all("seq_ae_score_ms" in r for r in rows):  # timings from before novelty=seq_ae have none
            cost["seq_ae_ms"] = [r["seq_ae_score_ms"] for r in rows]
        return cost
    except (ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"{where}: unreadable bench timings ({type(exc).__name__}: {exc})") from exc


def _seq_cost(cost: pd.DataFrame) -> str:
    """The sequence AE's slope beside the claim (not a claim of the paper: its conjecture's model)."""
    if "seq_ae_ms" not in cost:
        return ""
    return (f" The sequence AE (novelty=seq_ae, not in the paper): slope {stats.loglog_slope(cost['size'], cost['seq_ae_ms']):.2f}, "
            f"{cost['seq_ae_ms'].median() / cost['ae_ms'].median():.0f}x the AE's time per query batch.")


def section(cost: pd.DataFrame | None, cost_source: str, md) -> list[str]:
    """The report's claim-6 lines: kNN linear (slope 0.8-1.2) and the AE flat (|slope| < 0.1)."""
    if cost is None:
        return [CLAIM, "", f"_Not measured: no {cost_source}. `make bench` (or `make report`) writes it._", ""]
    knn, ae = stats.loglog_slope(cost["size"], cost["knn_ms"]), stats.loglog_slope(cost["size"], cost["ae_ms"])
    v = "holds" if 0.8 <= knn <= 1.2 and abs(ae) < 0.1 else "fails"
    return [CLAIM, "", md(cost), "",
            f"Slopes of log(time) on log(size) from {cost['size'].iloc[0]:,} to {cost['size'].iloc[-1]:,} "
            f"archived behaviours: kNN {knn:.2f} (linear: 0.8-1.2), AE {ae:.2f} (flat: |slope| < 0.1): "
            f"**{v}** (timings from {cost_source})." + _seq_cost(cost), ""]
