"""Is a finished run's metrics.csv the file the run wrote? A damaged file must never change a number.

A run seals its metrics.csv when it completes: the file is fsynced, then run.json records its row
count and SHA-256 (`metrics_seal`) before it says "complete". Every reader verifies the seal. A run
written before seals (the published bundles' runs) is checked by what its run.json summarised: the
final performance, best return and env steps are recomputed from the rows, the last line must be
whole, and no required column may hold NaN. A run that fails is `DamagedRun`: readers leave it out
with one line naming its folder and the reason (nsbench.results.tables.load), or fail with `strict`.
"""

from __future__ import annotations

import csv
import hashlib
import io
import math
import os
from pathlib import Path

import numpy as np

from nsbench.core.final import final_performance
from nsbench.results.run_folder import METRICS_FILE, DamagedRun, read_run_json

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

    raw = _raw(path, info)
    try:
        df = pd.read_csv(io.BytesIO(raw))
    except (ValueError, UnicodeDecodeError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise DamagedRun(f"{path}: unreadable metrics ({type(exc).__name__}: {str(exc).splitlines()[0]})") from exc
    check_rows(path, df, info)
    return df


def check(path: Path, info: dict) -> None:
    """verify()'s checks without pandas or a table, for what only asks whether a run is whole (a
    sweep's plan and its skips, a resume of a complete run): DamagedRun naming the file, or None."""
    raw = _raw(path, info)
    try:
        n, columns = _required_columns(path, raw)
    except DamagedRun:
        raise
    except (ValueError, UnicodeDecodeError, csv.Error) as exc:
        raise DamagedRun(f"{path}: unreadable metrics ({type(exc).__name__}: {str(exc).splitlines()[0]})") from exc
    _check_columns(path, n, columns, info)


def damage(run_dir: Path) -> str | None:
    """Why a complete run folder's results are damaged, or None if they are whole (or not complete)."""
    try:
        info = read_run_json(run_dir)
        if info and info.get("status") == "complete":
            check(Path(run_dir) / METRICS_FILE, info)
    except DamagedRun as exc:
        return str(exc)
    return None


def _raw(path: Path, info: dict) -> bytes:
    """The file's bytes: whole (its last line ends) and, where the run sealed it, the bytes it wrote."""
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
    return raw


# what pandas' read_csv reads as NaN (its default na_values), so both readers judge a file alike
_NA = {"", "#N/A", "#N/A N/A", "#NA", "-1.#IND", "-1.#QNAN", "-NaN", "-nan", "1.#IND", "1.#QNAN", "<NA>", "N/A",
       "NA", "NULL", "NaN", "None", "n/a", "nan", "null"}


def _required_columns(path, raw: bytes) -> tuple[int, dict[str, np.ndarray]]:
    """(rows, the REQUIRED columns present as float64) of a metrics.csv's bytes, read as pandas
    reads them: blank lines skipped, a short row's missing fields NaN, a long row an error."""
    # as pandas reads: a leading BOM dropped, \r and \r\n ending lines as \n does
    lines = csv.reader(io.StringIO(raw.decode("utf-8-sig"), newline=None))
    header = next(lines, None)
    if not header:
        raise ValueError("no columns to parse from file")
    where = {c: header.index(c) for c in REQUIRED if c in header}
    values = {c: [] for c in where}
    n = 0
    for n, row in enumerate((r for r in lines if len(r) > 1 or (r and r[0].strip())), 1):  # blank: skipped
        if len(row) > len(header):
            raise ValueError(f"expected {len(header)} fields in row {n}, saw {len(row)}")
        for c, i in where.items():
            text = row[i].strip() if i < len(row) else ""
            try:
                values[c].append(math.nan if text in _NA else float(text))
            except ValueError as exc:  # as check_rows says it of the table pandas reads
                raise DamagedRun(f"{path}: a required column holds what is not a number ({exc})") from exc
    return n, {c: np.asarray(v, dtype=np.float64) for c, v in values.items()}


def check_rows(where, df: pd.DataFrame, info: dict) -> None:
    """What a run's rows must agree with whatever file held them (a folder's metrics.csv, a bundle's
    rows): run.json's row count and summary, the generations in order, no NaN in a required column,
    env steps rising, best_return the running maximum of centre_return. DamagedRun names `where`."""
    try:
        columns = {c: df[c].to_numpy(np.float64) for c in REQUIRED if c in df}
    except (TypeError, ValueError) as exc:
        raise DamagedRun(f"{where}: a required column holds what is not a number ({exc})") from exc
    _check_columns(where, len(df), columns, info)


def _check_columns(where, n: int, df: dict[str, np.ndarray], info: dict) -> None:
    want = int(info.get("generations_done", info.get("generations", n)))
    if n != want or "generation" not in df or df["generation"].tolist() != list(range(want)):
        raise DamagedRun(f"{where}: truncated or corrupted metrics ({n} rows, run.json says {want})")
    missing = [c for c in REQUIRED if c not in df or np.isnan(df[c]).any()]
    if missing:
        raise DamagedRun(f"{where}: NaN or missing in required column {missing[0]!r}")
    centre = df["centre_return"]
    if not np.array_equal(df["best_return"], np.maximum.accumulate(centre)):
        raise DamagedRun(f"{where}: best_return is not the running maximum of centre_return in every row")
    if (np.diff(df["env_steps"]) <= 0).any():
        raise DamagedRun(f"{where}: env_steps does not rise from one generation to the next")
    _check_summary(where, df, info)


def _check_summary(path, df: dict[str, np.ndarray], info: dict) -> None:
    centre = df["centre_return"]
    found = {"final_performance": final_performance(centre), "best_return": float(centre.max()),
             "env_steps": float(df["env_steps"][-1])}
    for key in SUMMARISED:
        said = info.get(key)
        if said is None or (isinstance(said, float) and math.isnan(said) and math.isnan(found[key])):
            continue
        if not math.isclose(float(said), found[key], rel_tol=1e-9, abs_tol=1e-9):
            raise DamagedRun(f"{path}: its rows give {key} {found[key]:.6g}, run.json says {float(said):.6g}")
