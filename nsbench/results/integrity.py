"""Is a finished run's metrics.csv the file the run wrote? A damaged file must never change a number.

A run seals its metrics.csv when it completes: the file is fsynced, then run.json records its row
count and SHA-256 (`metrics_seal`) before it says "complete". Every reader verifies the seal. A run
written before seals (the published bundles' runs) is checked by what its run.json summarised: the
final performance, best return and env steps are recomputed from the rows, the last line must be
whole, and no required column may hold NaN. A run that fails is `DamagedRun`: readers leave it out
with one line naming its folder and the reason (nsbench.results.tables.load), or fail with `strict`.
"""

from __future__ import annotations

import hashlib
import io
import math
import os
from pathlib import Path

import numpy as np

from nsbench.core.final import final_performance
from nsbench.results.run_folder import DamagedRun

SEAL = "metrics_seal"
# never NaN in a run the trainer wrote (the others are NaN by design: novelty without a scorer, ...)
REQUIRED = ("generation", "env_steps", "centre_return", "centre_steps", "w", "nonfinite_members", "best_return")
SUMMARISED = ("final_performance", "best_return", "env_steps")  # what a legacy run.json lets us recompute


def seal(path: Path) -> dict:
    """fsync the finished metrics.csv and return what run.json records of it."""
    path = Path(path)
    with open(path, "rb") as f:
        os.fsync(f.fileno())
        raw = f.read()
    return {"rows": max(raw.count(b"\n") - 1, 0), "sha256": hashlib.sha256(raw).hexdigest()}


def verify(path: Path, info: dict) -> pd.DataFrame:
    """The rows of a complete run's metrics.csv, or DamagedRun naming the file and what is wrong.
    pandas loads here, not at import: a run's writer seals its file without it."""
    import pandas as pd

    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise DamagedRun(f"{path}: unreadable ({exc.strerror or exc})") from exc
    if raw and not raw.endswith(b"\n"):  # the likeliest damage (a partial copy) named as such, sealed or not
        raise DamagedRun(f"{path}: its last line is cut (no line end)")
    sealed = info.get(SEAL)
    if sealed and hashlib.sha256(raw).hexdigest() != sealed.get("sha256"):
        raise DamagedRun(f"{path}: not the file the run wrote (its SHA-256 differs from run.json's {SEAL})")
    try:
        df = pd.read_csv(io.BytesIO(raw))
    except (ValueError, UnicodeDecodeError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise DamagedRun(f"{path}: unreadable metrics ({type(exc).__name__}: {str(exc).splitlines()[0]})") from exc
    check_rows(path, df, info)
    return df


def check_rows(where, df: pd.DataFrame, info: dict) -> None:
    """What a run's rows must agree with whatever file held them (a folder's metrics.csv, a bundle's
    rows): run.json's row count and summary, the generations in order, no NaN in a required column,
    env steps rising, best_return the running maximum of centre_return. DamagedRun names `where`."""
    want = int(info.get("generations_done", info.get("generations", len(df))))
    if len(df) != want or "generation" not in df or df["generation"].tolist() != list(range(want)):
        raise DamagedRun(f"{where}: truncated or corrupted metrics ({len(df)} rows, run.json says {want})")
    missing = [c for c in REQUIRED if c not in df or df[c].isna().any()]
    if missing:
        raise DamagedRun(f"{where}: NaN or missing in required column {missing[0]!r}")
    centre = df["centre_return"].to_numpy(np.float64)
    if not np.array_equal(df["best_return"].to_numpy(np.float64), np.maximum.accumulate(centre)):
        raise DamagedRun(f"{where}: best_return is not the running maximum of centre_return in every row")
    if (np.diff(df["env_steps"].to_numpy()) <= 0).any():
        raise DamagedRun(f"{where}: env_steps does not rise from one generation to the next")
    _check_summary(where, df, info)


def _check_summary(path, df: pd.DataFrame, info: dict) -> None:
    centre = df["centre_return"].to_numpy(np.float64)
    found = {"final_performance": final_performance(centre), "best_return": float(centre.max()),
             "env_steps": float(df["env_steps"].iloc[-1])}
    for key in SUMMARISED:
        said = info.get(key)
        if said is None or (isinstance(said, float) and math.isnan(said) and math.isnan(found[key])):
            continue
        if not math.isclose(float(said), found[key], rel_tol=1e-9, abs_tol=1e-9):
            raise DamagedRun(f"{path}: its rows give {key} {found[key]:.6g}, run.json says {float(said):.6g}")
