"""Runs as tidy DataFrames: the one loader that turns any set of run folders and bundles into rows
(per generation or per run), checking each complete run's metrics (nsbench.results.integrity)."""

from __future__ import annotations

import warnings
from pathlib import Path

import pandas as pd

from nsbench.results import integrity
from nsbench.results.run_folder import (
    BEHAVIORS_FILE,
    METRICS_FILE,
    RUN_SUMMARY,
    DamagedRun,
    flatten,
    read_behaviors,
    read_config,
    read_run_json,
    run_dirs,
    run_fields,
    sweep_of,
)


def check_metrics(run_dir: Path, info: dict) -> pd.DataFrame:
    """A complete run's metrics.csv, or DamagedRun naming it when truncated or damaged (nsbench.results.integrity)."""
    return integrity.verify(Path(run_dir) / METRICS_FILE, info)


def _with_end_points(df: pd.DataFrame, run_dir: Path) -> pd.DataFrame:
    from nsbench.results.bundle import END_POINTS

    points = [None] * len(df)
    if (Path(run_dir) / BEHAVIORS_FILE).exists():
        b = read_behaviors(run_dir)
        by_gen = dict(zip(b["generation"].tolist(), b["final"]))
        points = [by_gen.get(g) for g in df["generation"]]
    return df.assign(**{END_POINTS: points})


def load(*paths, include_incomplete: bool = False, per: str = "generation", behaviors: bool = False,
         strict: bool = False, left_out: dict | None = None) -> pd.DataFrame:
    """A tidy DataFrame over every run under `paths` (folders, or results bundles `*.parquet`:
    nsbench.results.bundle), config values as dotted columns.

    per="generation": one row per (run, generation) with the metrics; per="run": one row per
    run with its summary (final_performance, best_return, ...). Every row also names its run's
    `sweep` (None for a lone run) and `config_hash` (equal hashes: the same computation). Runs that are not complete are
    skipped with a warning naming them, unless include_incomplete=True (then `status` tells).
    A run whose files are damaged (nsbench.results.integrity) is left out with a warning naming its folder and
    why, and added to `left_out` (run folder -> reason) where given; strict=True raises DamagedRun instead.
    behaviors=True adds `end_points`: each generation's (members + centre, d) BC end points where the run kept
    them (behaviors.npz), else None. A bundle's run_dir is the folder relative to its packed root.
    """
    from nsbench.results import bundle

    if per not in ("generation", "run"):
        raise ValueError(f"per={per!r}: allowed are 'generation', 'run'")
    frames = [bundle.tidy(p, per=per, behaviors=behaviors, strict=strict, left_out=left_out)
              for p in paths if bundle.is_bundle(p)]
    for d in run_dirs(*[p for p in paths if not bundle.is_bundle(p)]):
        try:
            frame = _run_frame(d, per, behaviors, include_incomplete)
        except DamagedRun as exc:
            if strict:
                raise
            warnings.warn(f"left out, damaged: {exc}", stacklevel=2)
            if left_out is not None:
                left_out[str(d)] = str(exc)
            continue
        if frame is not None:
            frames.append(frame)
    frames = [f for f in frames if len(f)]
    if not frames:
        return pd.DataFrame()
    return pd.concat(frames, ignore_index=True)


def _run_frame(d: Path, per: str, behaviors: bool, include_incomplete: bool) -> pd.DataFrame | None:
    """One run folder's tidy rows (None: not complete, and not asked for), or DamagedRun."""
    info = read_run_json(d)
    status = info.get("status")
    if status != "complete" and not include_incomplete:
        warnings.warn(f"skipping {status} run {d}", stacklevel=3)
        return None
    cfg = flatten(read_config(d))
    meta = {"run_dir": str(d), "status": status, "sweep": sweep_of(d), "config_hash": info.get("config_hash"),
            **run_fields(info), **cfg}
    df = check_metrics(d, info) if status == "complete" else pd.read_csv(d / METRICS_FILE)
    if per == "run":
        return pd.DataFrame([{**meta, **{k: info.get(k) for k in RUN_SUMMARY}}])
    return _with_end_points(df.assign(**meta), d) if behaviors else df.assign(**meta)
