"""The run record as the trainer writes it: run.json (status, summary, versions, kernels, the
pieces a run was computed in) and metrics.csv, one row per generation (columns: nsbench.core.metrics)."""

from __future__ import annotations

import csv
import json
import platform
import time
from pathlib import Path

from nsbench.core.atomic import atomic_write_text
from nsbench.core.final import FINAL_DEFINITION, final_performance
from nsbench.core.kernels import kernels
from nsbench.core.metrics import COLUMNS
from nsbench.results import integrity
from nsbench.results.run_folder import METRICS_FILE, RUN_FILE
from nsbench.run import provenance


class RunWriter:
    """The trainer's callback that writes a run folder (metrics.csv columns: nsbench.core.metrics)."""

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
        self.last_row = row  # what the trackers log (nsbench/run/trackers)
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
