"""Loading: our runs (via nsbench.results) and the authors' published runs (reference/)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from nsbench import results

REFERENCE = Path(__file__).resolve().parent / "reference"
TASK_ORDER = ["inverted_pendulum", "inverted_double_pendulum", "half_cheetah", "hopper"]
TASK_LABEL = {"inverted_pendulum": "InvertedPendulum", "inverted_double_pendulum": "InvertedDoublePendulum",
              "half_cheetah": "HalfCheetah", "hopper": "Hopper"}
METHOD_LABEL = {"es": "ES", "ns_knn": "NS-KNN", "ns_ae": "NS-AE", "nsr_knn": "NSR-KNN", "nsr_ae": "NSR-AE"}
METHOD_COLOR = {"es": "tab:gray", "ns_knn": "tab:blue", "ns_ae": "tab:orange", "nsr_knn": "tab:green",
                "nsr_ae": "tab:red"}


def load_runs(*paths, per="run") -> pd.DataFrame:
    """Complete runs only; incomplete ones are skipped with a warning naming them."""
    return results.load(*paths, per=per)


def reference_curves() -> pd.DataFrame:
    """The authors' learning curves (best configuration per task and method), gym v2."""
    return pd.read_csv(REFERENCE / "curves.csv.gz")


def reference_configurations() -> pd.DataFrame:
    """Per task and method of the authors' main runs: configurations run, best and median final mean."""
    return pd.read_csv(REFERENCE / "configurations.csv")


def validation_reference() -> pd.DataFrame:
    """The authors' runs of the configurations nsbench's defaults match (fig-validate)."""
    return pd.read_csv(REFERENCE / "validation.csv.gz")


def variant_of(metrics: pd.DataFrame) -> pd.Series:
    """Each row's variant: variant.name, or paper for runs made before variants existed."""
    if "variant.name" not in metrics:
        return pd.Series("paper", index=metrics.index)
    return metrics["variant.name"].fillna("paper")


def final_per_run(metrics: pd.DataFrame, keys: list[str], final: str = "paper") -> pd.DataFrame:
    """One row per run: the keys and its final performance (results.final_performance with
    the named definition: "paper", or "authors" for their box plots' value)."""
    rows = []
    for run_dir, g in metrics.groupby("run_dir", sort=True):
        g = g.sort_values("generation")
        row = {k: g[k].iloc[0] for k in keys}
        row.update(run_dir=run_dir, final=results.final_performance(g["centre_return"].to_numpy(), final))
        rows.append(row)
    return pd.DataFrame(rows)


def tasks_in(df: pd.DataFrame) -> list[str]:
    present = set(df["env.name"]) if len(df) else set()
    return [t for t in TASK_ORDER if t in present] + sorted(present - set(TASK_ORDER))


def sweep_coverage(root: Path, budget: str, sweeps, variant: str = "paper") -> pd.DataFrame:
    """Per sweep: its whole grid at this budget (composed from its config, so a launch of a subset
    cannot pass for the whole), how many of those points hold a complete result, and so whether a
    report drawn from it is whole."""
    from nsbench.sweep_summary import count_with_status, expected_points

    rows = []
    for sweep in sweeps:
        d = Path(root) / "sweeps" / sweep / budget
        names = expected_points(sweep, budget, [] if variant == "paper" else [f"variant={variant}"])
        complete = count_with_status(d, names, ("complete",))
        status = "complete" if complete == len(names) else "partial" if complete else "not run"
        rows.append({"sweep": sweep, "folder": str(d), "grid_points": len(names), "complete_runs": complete,
                     "status": status})
    return pd.DataFrame(rows)
