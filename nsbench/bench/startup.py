"""Start-up as a user meets it: `python -m nsbench` as a subprocess, from the process's start to
its first generation's start (run.json's pieces: nsbench/run/provenance.py; the trainer, recorder
and trackers built), for the default config and smoke runs, beside `--help`; medians of a few
launches, each against the process's whole time."""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from nsbench.results import run_folder

CASES = {"default config (1 generation)": ["generations=1"],
         "smoke run": ["budget=smoke", "rerun=off"],
         "ES smoke run (no torch model)": ["budget=smoke", "rerun=off", "method=es"]}


def _launch(args: list[str]) -> float:
    began = time.perf_counter()
    subprocess.run([sys.executable, "-m", "nsbench", *args], check=True, capture_output=True, text=True, timeout=900)
    return time.perf_counter() - began


def bench_startup(repeats: int = 3) -> list[dict]:
    """Per case: the median start-up and whole process time; for --help, its time alone."""
    rows = []
    for case, overrides in CASES.items():
        startups, walls = [], []
        for i in range(repeats):
            with tempfile.TemporaryDirectory() as tmp:
                walls.append(_launch([*overrides, "quiet=true", "plot=false", f"hydra.run.dir={tmp}/run"]))
                info = run_folder.read_run_json(Path(tmp) / "run")
                startups.append(info["pieces"][0]["startup_seconds"])
        startup, wall = statistics.median(startups), statistics.median(walls)
        rows.append({"case": case, "startup_s": startup, "process_s": wall, "startup_share": startup / wall})
    helps = [_launch(["--help"]) for _ in range(repeats)]
    rows.append({"case": "--help", "startup_s": statistics.median(helps), "process_s": statistics.median(helps),
                 "startup_share": 1.0})
    return rows
