"""Tuning studies read back (hydra_plugins/nsbench_optuna_sweeper writes them): each study's
finished trials in order, as a bundle keeps them and the report's tuning curve reads them. No
Hydra here, so the analysis can read a study (optuna is imported only when one is opened)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pandas loads only for a table: the optuna sweeper imports this module at every launch
    import pandas as pd

STUDY_FILE = "optuna.db"  # in the sweep folder: sweeps/tune/<budget>/<env>/<method>/optuna.db


def finished(sweep_dir: Path) -> list:
    """The study's finished trials, by number (their parameters with the types Optuna gave them)."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.load_study(study_name="tune", storage=f"sqlite:///{Path(sweep_dir) / STUDY_FILE}")
    done = [t for t in study.get_trials(deepcopy=False) if t.state == optuna.trial.TrialState.COMPLETE]
    return sorted(done, key=lambda t: t.number)


def trial_seed(sweep_dir: Path) -> int | None:
    """The seed the study's trials ran on (its last launch's multirun.yaml), None if unknown."""
    import yaml

    p = Path(sweep_dir) / "multirun.yaml"
    seed = (yaml.safe_load(p.read_text()) or {}).get("seed") if p.exists() else None
    return None if seed is None else int(seed)


def study_record(sweep_dir: Path) -> list[dict]:
    """The finished trials as a bundle keeps them (nsbench/results/packing.py): number, value, parameters."""
    return [{"number": t.number, "value": t.value, "params": dict(t.params)} for t in finished(sweep_dir)]


def trials_table(record: list[dict]) -> pd.DataFrame:
    """A study record as trials(): one row per finished trial in order, with the best so far."""
    import pandas as pd

    df = pd.DataFrame([{"trial": i + 1, "number": r["number"], "value": r["value"],
                        **{f"param {k}": v for k, v in r["params"].items()}} for i, r in enumerate(record)])
    if len(df):
        df["best so far"] = df["value"].cummax()
    return df
