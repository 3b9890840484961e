"""Run folders on disk and the one loader that turns any set of them into a tidy DataFrame.

A run folder (Hydra's output dir) holds `.hydra/config.yaml` (the resolved config, written by
Hydra), `metrics.csv` (one row per generation, appended as the run goes) and `run.json`
(status, summary, versions, the floating-point kernels: nsbench.kernels). `run.json` says "complete" only after the last generation was
written, and every write of it is atomic, so a killed run never looks finished.
"""

from __future__ import annotations

import csv
import json
import math
import platform
import time
import warnings
import zipfile
from pathlib import Path

import pandas as pd
import yaml

from nsbench import integrity, provenance
from nsbench.atomic import atomic_write_text
from nsbench.final import (FINAL_DEFINITION, FINAL_DEFINITIONS, FINAL_FRACTION,  # noqa: F401 -- the results API
                           TRAILING_WINDOW, final_performance, trailing_mean, updates_done)
from nsbench.integrity import DamagedRun
from nsbench.kernels import kernels
from nsbench.kernels import label as kernel_label
from nsbench.metrics import COLUMNS

RUN_FILE = "run.json"
METRICS_FILE = "metrics.csv"
CONFIG_FILE = ".hydra/config.yaml"
OVERRIDES_FILE = ".hydra/overrides.yaml"  # the run's command-line overrides, as Hydra recorded them


def evaluation_return(info: dict | None) -> float:
    """The mean return of a run's final-centre evaluation episodes (NaN where it ran none)."""
    ev = (info or {}).get("evaluation") or {}
    return float(ev["mean"]) if "mean" in ev else math.nan


WHEN = ("run_started", "run_pieces")  # when and from which stretches a run ran: differ between reruns of one config


def run_fields(info: dict | None) -> dict:
    """The run.json fields every tidy row carries beside the config: the kernels it computed with, its
    evaluation episodes' mean, and what the audit of a confirmatory study reads (analysis/audit.py)."""
    info = info or {}
    return {"run_kernels": kernel_label(info.get("kernels")), "evaluation_return": evaluation_return(info),
            "run_git_commit": info.get("git_commit"), "run_git_dirty": info.get("git_dirty"),
            "run_started": info.get("started"), "run_pieces": json.dumps(provenance.pieces(info), sort_keys=True)}


def read_run_json(run_dir: Path) -> dict | None:
    p = Path(run_dir) / RUN_FILE
    if not p.exists():
        return None
    try:
        info = json.loads(p.read_bytes())
    except (OSError, json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise DamagedRun(f"{p}: corrupted run file ({type(exc).__name__}: {exc})") from exc
    if not isinstance(info, dict) or "status" not in info:
        raise DamagedRun(f"{p}: corrupted run file (not a run's record)")
    return info


def mark(run_dir: Path, **fields) -> None:
    """Add fields to an existing run.json (e.g. a run that cannot resume: status failed and why)."""
    info = read_run_json(run_dir) or {}
    info.update(fields, finished=time.time())
    atomic_write_text(Path(run_dir) / RUN_FILE, json.dumps(info, indent=2, allow_nan=True))


class RunWriter:
    """The trainer's callback that writes a run folder (metrics.csv columns: nsbench.metrics)."""

    def __init__(self, run_dir: Path, generations: int, config_hash: str):
        self.dir = Path(run_dir)
        self.dir.mkdir(parents=True, exist_ok=True)
        self.generations, self.config_hash = generations, config_hash
        self.started = time.time()
        piece = provenance.piece(self.started)
        self.info = {"status": "running", "config_hash": config_hash, "generations": generations,
                     "started": self.started, "versions": provenance.versions(), "git_commit": piece["git_commit"],
                     "git_dirty": piece["git_dirty"], "host": platform.node(), "kernels": kernels(), "pieces": [piece]}
        self._write_info()
        self._file = open(self.dir / METRICS_FILE, "w", newline="")
        self._csv = csv.DictWriter(self._file, fieldnames=COLUMNS, extrasaction="ignore")
        self._csv.writeheader()
        self._file.flush()

    def _write_info(self) -> None:
        atomic_write_text(self.dir / RUN_FILE, json.dumps(self.info, indent=2, allow_nan=True))

    def rewrite(self, history: list[dict]) -> None:
        """Put back the rows of a resumed run (metrics.csv then matches the checkpoint). The wall
        clock goes on from the checkpoint's last wall_time, so wall_time and wall_seconds count the
        seconds the run computed over all its pieces, not since this resume."""
        for row in history:
            self._csv.writerow(row)
        self._file.flush()
        elapsed = history[-1].get("wall_time") if history else None
        if elapsed is not None:
            self.started = time.time() - float(elapsed)
            self.record(started=self.started)

    def on_generation(self, record) -> None:
        # Into the trainer's history too: the checkpoint then keeps it for a resume (rewrite above).
        record.metrics["wall_time"] = time.time() - self.started
        row = dict(record.metrics)
        self._csv.writerow(row)
        self.last_row = row  # what the trackers log (nsbench/trackers)
        self._file.flush()

    def record(self, **fields) -> None:
        """Add fields to run.json now (e.g. the kernels a resumed run began under)."""
        self.info.update(fields)
        self._write_info()

    def finish(self, history: list[dict], evaluation: dict | None = None) -> dict:
        """evaluation: the final centre's K evaluation episodes (RunSession.evaluation), where asked for."""
        self._file.close()
        centre = [h["centre_return"] for h in history]
        self.info[integrity.SEAL] = integrity.seal(self.dir / METRICS_FILE)  # fsynced before "complete" is said
        if evaluation is not None:
            self.info["evaluation"] = evaluation
        self.info.update(status="complete", finished=time.time(), generations_done=len(history),
                         final_performance=final_performance(centre), final_definition=FINAL_DEFINITION,
                         best_return=float(max(centre)), env_steps=int(history[-1]["env_steps"]),
                         wall_seconds=time.time() - self.started)
        self._write_info()
        return self.info

    def fail(self, error: str, status: str = "failed") -> None:
        """status "interrupted": stopped on a signal, resumable by the same command."""
        if not self._file.closed:
            self._file.close()
        self.info.update(status=status, error=error, finished=time.time())
        self._write_info()


# --- loading -------------------------------------------------------------------------------

def flatten(d, prefix="") -> dict:
    """Nested config -> dotted keys (lists as comma-joined text): the tidy frames' config columns."""
    out = {}
    for k, v in (d or {}).items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        elif isinstance(v, (list, tuple)):
            out[key] = ",".join(str(x) for x in v)
        else:
            out[key] = v
    return out


def run_dirs(*paths) -> list[Path]:
    """Every run folder (one holding run.json) under the given folders, sorted."""
    found = set()
    for p in paths:
        p = Path(p)
        if (p / RUN_FILE).exists():
            found.add(p)
        found.update(f.parent for f in p.rglob(RUN_FILE))
    return sorted(found)


def read_config(run_dir: Path) -> dict:
    """The resolved config as plain data (yaml.safe_load: nothing is instantiated)."""
    p = Path(run_dir) / CONFIG_FILE
    try:
        return yaml.safe_load(p.read_text()) or {}
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise DamagedRun(f"{p}: unreadable config ({type(exc).__name__}: {str(exc).splitlines()[0]})") from exc


def sweep_of(run_dir: Path) -> str | None:
    """The sweep a run was launched by (its `+sweep=NAME` override), or None for a lone run."""
    p = Path(run_dir) / OVERRIDES_FILE
    if not p.exists():
        return None
    try:
        overrides = yaml.safe_load(p.read_text()) or []
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise DamagedRun(f"{p}: unreadable overrides ({type(exc).__name__})") from exc
    if not isinstance(overrides, list):
        raise DamagedRun(f"{p}: unreadable overrides (not a list)")
    return sweep_in(overrides)


def sweep_in(overrides) -> str | None:
    """The NAME of a `+sweep=NAME` among command-line overrides, or None."""
    for o in overrides:
        key, _, value = str(o).lstrip("+~").partition("=")
        if key == "sweep":
            return value
    return None


def check_metrics(run_dir: Path, info: dict) -> pd.DataFrame:
    """A complete run's metrics.csv, or DamagedRun naming it when truncated or damaged (nsbench.integrity)."""
    return integrity.verify(Path(run_dir) / METRICS_FILE, info)


def damage(run_dir: Path) -> str | None:
    """Why a complete run folder's results are damaged (nsbench.integrity), or None if they are whole."""
    try:
        info = read_run_json(run_dir)
        if info and info.get("status") == "complete":
            check_metrics(run_dir, info)
    except DamagedRun as exc:
        return str(exc)
    return None


RUN_SUMMARY = ("final_performance", "best_return", "env_steps", "wall_seconds", "generations_done", "error")


def read_behaviors(run_dir: Path) -> dict:
    from nsbench.behavior_log import BEHAVIORS_FILE, read

    try:
        kept = read(run_dir)
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as exc:
        raise DamagedRun(f"{Path(run_dir) / BEHAVIORS_FILE}: unreadable behaviours ({type(exc).__name__})") from exc
    if not {"generation", "final", "returns"} <= set(kept):
        raise DamagedRun(f"{Path(run_dir) / BEHAVIORS_FILE}: unreadable behaviours (arrays missing)")
    return kept


def _with_end_points(df: pd.DataFrame, run_dir: Path) -> pd.DataFrame:
    from nsbench.behavior_log import BEHAVIORS_FILE
    from nsbench.bundle import END_POINTS

    points = [None] * len(df)
    if (Path(run_dir) / BEHAVIORS_FILE).exists():
        b = read_behaviors(run_dir)
        by_gen = dict(zip(b["generation"].tolist(), b["final"]))
        points = [by_gen.get(g) for g in df["generation"]]
    return df.assign(**{END_POINTS: points})


def load(*paths, include_incomplete: bool = False, per: str = "generation", behaviors: bool = False,
         strict: bool = False, left_out: dict | None = None) -> pd.DataFrame:
    """A tidy DataFrame over every run under `paths` (folders, or results bundles `*.parquet`:
    nsbench.bundle), config values as dotted columns.

    per="generation": one row per (run, generation) with the metrics; per="run": one row per
    run with its summary (final_performance, best_return, ...). Every row also names its run's
    `sweep` (None for a lone run) and `config_hash` (equal hashes: the same computation). Runs that are not complete are
    skipped with a warning naming them, unless include_incomplete=True (then `status` tells).
    A run whose files are damaged (nsbench.integrity) is left out with a warning naming its folder and
    why, and added to `left_out` (run folder -> reason) where given; strict=True raises DamagedRun instead.
    behaviors=True adds `end_points`: each generation's (members + centre, d) BC end points where the run kept
    them (behaviors.npz), else None. A bundle's run_dir is the folder relative to its packed root.
    """
    from nsbench import bundle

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
