"""A run folder's layout, in one place: every file a run keeps, by name, and the readers of its
records (run.json, the resolved config, the overrides, behaviours). Writers live in nsbench.run
(the run record: run/writer.py) and nsbench.results (bundles unpacked); readers of the metrics as
tables in results/tables.py.

A run folder (Hydra's output dir) holds `.hydra/config.yaml` (the resolved config, written by
Hydra), `metrics.csv` (one row per generation, appended as the run goes) and `run.json`
(status, summary, versions, the floating-point kernels: nsbench.core.kernels). `run.json` says
"complete" only after the last generation was written, and every write of it is atomic, so a
killed run never looks finished. docs/ARCHITECTURE.md has the whole table.
"""

from __future__ import annotations

import json
import math
import time
import zipfile
from pathlib import Path

import yaml

from nsbench import viz
from nsbench.core.atomic import atomic_write_text
from nsbench.core.kernels import label as kernel_label

RUN_FILE = "run.json"
METRICS_FILE = "metrics.csv"
FIGURE_FILE = "learning_curve.png"  # the learning curve every run draws (viz/curve.py)
CONFIG_FILE = ".hydra/config.yaml"
OVERRIDES_FILE = ".hydra/overrides.yaml"  # the run's command-line overrides, as Hydra recorded them
BEHAVIORS_FILE = "behaviors.npz"  # every member's BC end point per generation (run/behavior_log.py)
CHECKPOINT_FILE = "checkpoint.pt"
PREVIOUS_FILE = "checkpoint.prev.pt"  # the one before: what a damaged checkpoint.pt falls back on
LOCK_FILE = ".lock"  # held while a process runs the folder (run/lock.py)
TRACKERS_FILE = "trackers.json"  # which generations each tracker logged (run/trackers)
RECORDING_FILE = viz.RECORDING_FILE  # named by the recorder, a lower layer (viz/rerun_recorder.py)
ERROR_FILE = "error.txt"  # the traceback of a run's last failure (launch/cli.py), removed once it completes
# in a sweep folder
SUMMARY_FILE = "summary.csv"  # every grid point and its state (launch/sweep_summary.py; .parquet beside it)
LAUNCHES_FILE = "launches.jsonl"  # one line per launch of a sweep folder: its grid and overrides
PROGRESS_FILE = ".progress.json"  # the sweep's progress line's state (launch/sweep_summary.py)
FINISHED = ("complete", "failed")


class DamagedRun(ValueError):
    """A complete run whose files are not what it wrote; the message names the file and why."""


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
            "run_started": info.get("started"), "run_pieces": json.dumps(pieces(info), sort_keys=True)}


def pieces(info: dict) -> list[dict]:
    """A run.json's pieces, oldest first (a run from before they were recorded: one, from its top-level fields)."""
    return list(info.get("pieces") or [{"git_commit": info.get("git_commit"), "git_dirty": info.get("git_dirty"),
                                        "host": info.get("host"), "began": info.get("started"), "from_generation": 0}])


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


RUN_SUMMARY = ("final_performance", "best_return", "env_steps", "wall_seconds", "generations_done", "error")


def read_behavior_arrays(path: Path) -> dict:
    """{"generation": (G,), "final": (G, n + 1, d) last BC points (the centre last), "returns":
    (G, n + 1)} of a run folder's behaviors.npz."""
    import numpy as np

    with np.load(Path(path) / BEHAVIORS_FILE) as f:
        return {k: f[k] for k in f.files}


def read_behaviors(run_dir: Path) -> dict:
    try:
        kept = read_behavior_arrays(run_dir)
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as exc:
        raise DamagedRun(f"{Path(run_dir) / BEHAVIORS_FILE}: unreadable behaviours ({type(exc).__name__})") from exc
    if not {"generation", "final", "returns"} <= set(kept):
        raise DamagedRun(f"{Path(run_dir) / BEHAVIORS_FILE}: unreadable behaviours (arrays missing)")
    return kept


def kept_hash(run_dir: Path) -> str | None:
    """The config hash of the run a folder keeps: a complete one, or one its checkpoint resumes
    (interrupted, killed while running, failed after a checkpoint); else None."""
    try:
        info = read_run_json(run_dir)
    except ValueError:
        return None
    resumable = any((Path(run_dir) / name).exists() for name in (CHECKPOINT_FILE, PREVIOUS_FILE))
    if not info or not (info.get("status") == "complete" or resumable):
        return None
    return info.get("config_hash")


def count_with_status(sweep_dir: Path, names, statuses=FINISHED) -> int:
    """How many of the named run folders have a run.json whose status is one of `statuses`."""
    done = 0
    for name in names:
        try:
            info = read_run_json(Path(sweep_dir) / name)
        except ValueError:
            info = None
        done += bool(info and info.get("status") in statuses)
    return done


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
