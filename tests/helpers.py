"""Shared by the tests: run the CLI as a user would, compose a config as the CLI would."""

import os
import re
import subprocess
import sys
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RERUN = str(Path(sys.executable).with_name("rerun"))  # the viewer CLI the rerun-sdk wheel installs


def run_cli(*overrides, cwd=None, check=True, timeout=600):
    """Run `python -m nsbench` as a user would; returns the CompletedProcess."""
    env = dict(os.environ, PYTHONUNBUFFERED="1", HYDRA_FULL_ERROR="0")
    proc = subprocess.run([sys.executable, "-m", "nsbench", *overrides], cwd=cwd or ROOT, env=env,
                          capture_output=True, text=True, timeout=timeout)
    if check and proc.returncode != 0:
        raise AssertionError(f"exit {proc.returncode}\nSTDOUT:\n{proc.stdout[-3000:]}\nSTDERR:\n{proc.stderr[-3000:]}")
    return proc


SMOKE_SWEEP = ["-m", "budget=smoke", "rerun=off", "quiet=true", "method=es,nsr_knn", "seed=0,1"]


def sweep_metrics(tmp_path, launcher, *args):
    """A sweep's metrics through `launcher` (the smoke sweep unless `args`), as the comparisons of
    launchers need them: without timings, dates, or how the jobs ran (a launcher pins one worker
    per job), one row per (grid point, generation)."""
    from nsbench.core.metrics import TIMING
    from nsbench.results import run_folder, tables

    d = tmp_path / launcher
    run_cli(*(args or SMOKE_SWEEP), f"launcher={launcher}", f"hydra.sweep.dir={d}")
    df = tables.load(d).drop(columns=[*TIMING, *run_folder.WHEN, "hydra.launcher", "workers"], errors="ignore")
    df["point"] = df["run_dir"].str.rsplit("/", n=1).str[-1]
    return df.drop(columns=["run_dir"]).sort_values(["point", "generation"]).reset_index(drop=True)


def smoke_config(**over):
    """A composed smoke config as a plain dict, without the CLI (fast unit-level runs)."""
    from nsbench.config.store import compose_config

    return compose_config(["budget=smoke", "rerun=off", "quiet=true"] + [f"{k}={v}" for k, v in over.items()])


def entity_rows(rrd: Path) -> Counter:
    """Rows logged per (entity path) in a recording, from `rerun rrd print -v`."""
    env = dict(os.environ, RERUN_ANALYTICS="0")
    out = subprocess.run([RERUN, "rrd", "print", "-v", str(rrd)], capture_output=True, text=True, env=env,
                         check=True).stdout
    rows = Counter()
    for m in re.finditer(r"with (\d+) rows .*? - (/\S+) - data columns: \[(.*?)\]", out):
        if "Blueprint" not in m.group(3) and "SeriesLines" not in m.group(3):
            rows[m.group(2)] += int(m.group(1))
    return rows


def entity_columns(rrd: Path, entity: str) -> dict:
    """{column name: numpy array over rows} of every chunk logged at `entity` in a recording, rows
    of all its chunks in order (rerun's own RRD reader)."""
    import numpy as np
    import rerun.chunk

    out: dict = {}
    for chunk in rerun.chunk.RrdReader(str(rrd)).store().stream():
        if chunk.entity_path != entity:
            continue
        batch = chunk.to_record_batch()
        for name in batch.schema.names:
            values = [np.asarray(v) for v in batch.column(name).to_pylist()] if "controls" not in name else None
            if values is not None:
                out.setdefault(name, []).extend(values)
    return {k: np.asarray(v) for k, v in out.items()}


def rows_written(metrics: Path) -> int:
    """Rows a running run's metrics.csv holds; 0 before it has its header (the runner opens the file,
    then writes the header: a poll can land between)."""
    import pandas as pd

    try:
        return len(pd.read_csv(metrics))
    except (FileNotFoundError, pd.errors.EmptyDataError):
        return 0


def kill_after_checkpoint(overrides, run_dir: Path, rows: int, timeout: float = 180.0) -> int:
    """Start `python -m nsbench OVERRIDES hydra.run.dir=RUN_DIR`, SIGKILL it once it has a checkpoint
    and at least `rows` metrics rows; returns the rows metrics.csv held when it died."""
    import signal
    import time

    import pandas as pd

    proc = subprocess.Popen([sys.executable, "-m", "nsbench", *overrides, f"hydra.run.dir={run_dir}"], cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    metrics = Path(run_dir) / "metrics.csv"
    deadline = time.time() + timeout
    while time.time() < deadline:
        done = rows_written(metrics)
        if (Path(run_dir) / "checkpoint.pt").exists() and done >= rows:
            break
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    return len(pd.read_csv(metrics))


class CrashAt:
    """A trainer callback that raises after generation `g` was written and checkpointed (the
    machine going away mid-run), for runner.run(..., extra_callbacks=[CrashAt(g)])."""

    def __init__(self, generation: int):
        self.generation = generation

    def on_generation(self, record) -> None:
        if record.generation == self.generation:
            raise RuntimeError("the machine went away")
