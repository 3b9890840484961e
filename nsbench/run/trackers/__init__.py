"""Experiment trackers beside metrics.csv (tracker=[tensorboard,mlflow,wandb]): every metric of
nsbench.core.metrics, under its own name, at step = generation, from the main process only.

One callback (Trackers) feeds every sink the row the run writer just wrote, so a sink holds
what metrics.csv holds. A resumed run continues the same tracker run (ids kept in the run
folder's trackers.json): each sink first catches up on the generations the checkpoint holds and
it lacks (after a kill, or a tracker added at resume), then skips those it already has, so no
step is logged twice. A sink that fails mid-run is switched off with a warning: a tracker never
stops a run. The trainer never imports this package: the runner adds the callback when the
config names a tracker, and check() refuses a missing library or an unreachable store before
training.
"""

from __future__ import annotations

import importlib
import importlib.util
import json
import logging
from dataclasses import dataclass
from pathlib import Path

from nsbench.config.checks import ConfigError
from nsbench.core.atomic import atomic_write_text
from nsbench.core.metrics import COLUMNS
from nsbench.results.run_folder import FIGURE_FILE, METRICS_FILE
from nsbench.results.run_folder import TRACKERS_FILE as STATE_FILE

log = logging.getLogger("nsbench")
EXTRA = 'pip install -e ".[tracking]"'
# tracker name -> (the module of its sink, the library it needs)
SINKS = {"tensorboard": ("nsbench.run.trackers.tensorboard_sink", "tensorboard"),
         "mlflow": ("nsbench.run.trackers.mlflow_sink", "mlflow"),
         "wandb": ("nsbench.run.trackers.wandb_sink", "wandb")}


@dataclass
class RunInfo:
    """What a sink needs to know of the run it tracks."""
    run_dir: Path
    config: dict          # the resolved config
    config_hash: str
    git_commit: str | None
    start: int            # the generation this process starts at (> 0 when resumed)
    saved: dict | None    # what this sink stored in trackers.json for this config, or None
    superseded: bool      # the folder held another config's tracker runs: the sink starts afresh

    @property
    def name(self) -> str:
        return self.run_dir.name

    @property
    def tags(self) -> dict:
        cfg = self.config
        return {"config_hash": self.config_hash, "seed": str(cfg["seed"]), "env": cfg["env"]["name"],
                "method": cfg["method"]["name"], "variant": (cfg.get("variant") or {}).get("name", "paper"),
                "git_commit": self.git_commit or "unknown"}


def selected(cfg: dict) -> dict:
    """{tracker name: its options} for the trackers a config names (none by default)."""
    return dict(cfg.get("tracker") or {})


def check(cfg: dict) -> None:
    """Before training: each named tracker's library is installed and its store reachable."""
    for name, opts in selected(cfg).items():
        module, library = SINKS[name]
        if importlib.util.find_spec(library) is None:
            raise ConfigError(f"tracker={name} needs the {library} package: {EXTRA}")
        sink = importlib.import_module(module)
        if hasattr(sink, "check"):
            sink.check(opts)


def row_values(row: dict) -> dict:
    """A metrics row as the sinks log it: every column of metrics.csv (None where the row lacks it)."""
    return {k: row.get(k) for k in COLUMNS}


class Trackers:
    """The trainer callback: opens every named sink, catches each up on the history it lacks, logs
    each generation's metrics.csv row to each, and finishes them with the run's status."""

    def __init__(self, cfg: dict, run_dir: Path, writer, config_hash: str, history: list[dict]):
        self.run_dir, self.writer = Path(run_dir), writer
        self.run_dir.mkdir(parents=True, exist_ok=True)
        saved, superseded = self._read_state(config_hash)
        self.sinks, self._kept = {}, dict(saved)  # a sink that does not start keeps its run id for next time
        for name, opts in selected(cfg).items():
            info = RunInfo(self.run_dir, cfg, config_hash, writer.info.get("git_commit"), len(history),
                           saved.get(name), superseded)
            module = importlib.import_module(SINKS[name][0])
            try:
                self.sinks[name] = sink = module.open_sink(opts, info)
            except Exception as exc:  # check() passed, so the store was there: the run goes on without it
                log.warning(f"tracker {name} not started for {self.run_dir}: {type(exc).__name__}: {exc}")
                continue
            self._guard(name, lambda: [sink.log(r["generation"], row_values(r)) for r in history
                                       if r["generation"] > sink.logged_through])
        self._save_state(config_hash)

    def _read_state(self, config_hash: str) -> tuple[dict, bool]:
        path = self.run_dir / STATE_FILE
        state = json.loads(path.read_text()) if path.exists() else {}
        if state and state.get("config_hash") != config_hash:
            return {}, True  # another config ran here: its tracker runs are kept apart, new ones start
        return state.get("sinks", {}), False

    def _save_state(self, config_hash: str) -> None:
        state = {"config_hash": config_hash, "sinks": {**self._kept, **{n: s.state() for n, s in self.sinks.items()}}}
        atomic_write_text(self.run_dir / STATE_FILE, json.dumps(state, indent=2))

    def _guard(self, name: str, action) -> None:
        """Run one sink's action; a failure switches that sink off (with a warning), never the run."""
        if name not in self.sinks:
            return
        try:
            action()
        except Exception as exc:  # a tracker is a spectator: the run goes on without it
            log.warning(f"tracker {name} switched off for {self.run_dir}: {type(exc).__name__}: {exc}")
            self.sinks.pop(name)

    def on_generation(self, record) -> None:
        row = self.writer.last_row
        for name, sink in list(self.sinks.items()):
            if row["generation"] > sink.logged_through:
                self._guard(name, lambda: sink.log(row["generation"], row_values(row)))

    def finish(self, status: str) -> None:
        """status: complete (artifacts logged where the sink keeps them), interrupted or failed."""
        artifacts = [p for p in (self.run_dir / FIGURE_FILE, self.run_dir / METRICS_FILE,
                                 *sorted(self.run_dir.glob("recording*.rrd"))) if p.exists()] \
            if status == "complete" else []  # every segment of a resumed run's recording
        for name, sink in list(self.sinks.items()):
            self._guard(name, lambda: sink.finish(status, artifacts))
