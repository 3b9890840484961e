"""Experiment trackers beside metrics.csv (tracker=[tensorboard,mlflow,wandb]): every metric of
nsbench.metrics, under its own name, at step = generation, from the main process only.

One callback (Trackers) feeds every sink the row the run writer just wrote, so a sink holds
what metrics.csv holds. A resumed run continues the same tracker run (ids kept in the run
folder's trackers.json) and skips the generations the sink already has, so no step is logged
twice. The trainer never imports this package: the runner adds the callback when the config
names a tracker, and check() refuses a missing library or an unreachable store before training.
"""

from __future__ import annotations

import importlib
import importlib.util
import json
from dataclasses import dataclass
from pathlib import Path

from nsbench.atomic import atomic_write_text
from nsbench.config.checks import ConfigError
from nsbench.metrics import COLUMNS

STATE_FILE = "trackers.json"
EXTRA = 'pip install -e ".[tracking]"'
# tracker name -> (the module of its sink, the library it needs)
SINKS = {"tensorboard": ("nsbench.trackers.tensorboard_sink", "tensorboard"),
         "mlflow": ("nsbench.trackers.mlflow_sink", "mlflow"),
         "wandb": ("nsbench.trackers.wandb_sink", "wandb")}


@dataclass
class RunInfo:
    """What a sink needs to know of the run it tracks."""
    run_dir: Path
    config: dict          # the resolved config
    config_hash: str
    git_commit: str | None
    start: int            # the generation this process starts at (> 0 when resumed)
    saved: dict | None    # what this sink stored in trackers.json last time (its run id), or None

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


class Trackers:
    """The trainer callback: opens every named sink, logs each generation's metrics.csv row to
    each, and finishes them with the run's status (complete, interrupted or failed)."""

    def __init__(self, cfg: dict, run_dir: Path, writer, config_hash: str, start: int):
        self.run_dir, self.writer = Path(run_dir), writer
        self.run_dir.mkdir(parents=True, exist_ok=True)
        state = self._read_state(config_hash)
        self.sinks = {}
        for name, opts in selected(cfg).items():
            info = RunInfo(self.run_dir, cfg, config_hash, writer.info.get("git_commit"), start, state.get(name))
            self.sinks[name] = importlib.import_module(SINKS[name][0]).open_sink(opts, info)
        self._save_state(config_hash)

    def _read_state(self, config_hash: str) -> dict:
        path = self.run_dir / STATE_FILE
        state = json.loads(path.read_text()) if path.exists() else {}
        return state.get("sinks", {}) if state.get("config_hash") == config_hash else {}  # another config: new runs

    def _save_state(self, config_hash: str) -> None:
        state = {"config_hash": config_hash, "sinks": {n: s.state() for n, s in self.sinks.items()}}
        atomic_write_text(self.run_dir / STATE_FILE, json.dumps(state, indent=2))

    def on_generation(self, record) -> None:
        row = self.writer.last_row
        values = {k: row[k] for k in COLUMNS}
        for sink in self.sinks.values():
            if row["generation"] > sink.logged_through:
                sink.log(row["generation"], values)

    def finish(self, status: str) -> None:
        """status: complete (artifacts logged where the sink keeps them), interrupted or failed."""
        artifacts = [p for p in (self.run_dir / "learning_curve.png", self.run_dir / "metrics.csv",
                                 self.run_dir / "recording.rrd") if p.exists()] if status == "complete" else []
        for sink in self.sinks.values():
            sink.finish(status, artifacts)
