"""Where a run folder sits: the sweep it belongs to and the results folder around it (the
recordings' application id, the trackers' experiment and group, the MLflow store's place)."""

from __future__ import annotations

from pathlib import Path


def sweep_group(run_dir: Path) -> str:
    """The name a run's sweep goes by in viewers and trackers: results/sweeps/<sweep>/<budget>/<point>
    -> '<sweep>_<budget>'; 'runs' for a run outside a sweep."""
    parts = Path(run_dir).resolve().parts
    return "_".join(parts[parts.index("sweeps") + 1: -1]) if "sweeps" in parts else "runs"


def results_root(run_dir: Path) -> Path:
    """The results folder a run lives in (the parent of its sweeps/ or runs/), where shared stores
    such as the MLflow database go; the run folder's parent when it is in neither."""
    run_dir = Path(run_dir).resolve()
    for parent in run_dir.parents:
        if parent.name in ("sweeps", "runs"):
            return parent.parent
    return run_dir.parent
